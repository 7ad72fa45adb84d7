"""Figures for docs/nonprehensile.md (matplotlib, Agg).  ``python -m jaxsim.nonprehensile.figures OUTDIR``."""

from __future__ import annotations

import sys
from pathlib import Path

import jax
import jax.numpy as jnp
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .planner3r import grow, inverse, link_segments, plan  # noqa: E402
from .workspace import disk_workspace_radii, seed_radii  # noqa: E402


def disk_push_rhs(s, u, R, r, rho, alpha):
    """Disk (COM at center) pushed at world contact angle β with tilt γ ∈ [−α, α] and magnitude a ∈ [0, 1]."""
    beta, gam, a = u[0], alpha * u[1], u[2]
    e = jnp.stack([jnp.cos(beta), jnp.sin(beta)])
    p = s[:2] + r * e
    ok = jnp.sum(p**2) <= R**2
    n = -e
    f = a * ok * jnp.stack([jnp.cos(gam) * n[0] - jnp.sin(gam) * n[1], jnp.sin(gam) * n[0] + jnp.cos(gam) * n[1]])
    tau = r * (e[0] * f[1] - e[1] * f[0])
    return jnp.concatenate([s[3:], f, (tau / rho**2)[None]])


def accessible_samples(R=1.0, r=0.4, alpha=0.4, n_x=61, n_v=41, K=6, steps=100, dt=0.02, seed=0):
    """Monte-Carlo accessibility on the (x, ẋ) slice: spread of final states over K random control sequences."""
    rho = r / np.sqrt(2)
    X, V = np.meshgrid(np.linspace(-3, 3, n_x), np.linspace(-2, 2, n_v))
    S0 = np.zeros((X.size, 6))
    S0[:, 0], S0[:, 3] = X.ravel(), V.ravel()
    key = jax.random.PRNGKey(seed)
    U = jax.random.uniform(key, (K, X.size, steps, 3), minval=jnp.array([-np.pi, -1, 0]),
                           maxval=jnp.array([np.pi, 1, 1]))

    def roll(s0, us):
        def step(s, u):
            s1 = s + dt * disk_push_rhs(s + 0.5 * dt * disk_push_rhs(s, u, R, r, rho, alpha), u, R, r, rho, alpha)
            return s1, s1[jnp.array([0, 3])]

        return jax.lax.scan(step, s0, us)

    final, paths = jax.jit(jax.vmap(jax.vmap(roll), in_axes=(None, 0)))(jnp.asarray(S0, jnp.float32), U)
    spread = np.asarray(jnp.std(final, axis=0).max(-1)).reshape(X.shape)
    return X, V, spread, np.asarray(paths[0, :: max(1, X.size // 40)])


def fig_accessible(out: Path, R=1.0, r=0.4, alpha=0.4, horizon=2.0):
    X, V, spread, paths = accessible_samples(R, r, alpha, steps=int(horizon / 0.02))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.contourf(X, V, spread > 1e-6, levels=[0.5, 1.5], colors=["#9ecae1"])
    for p in paths:
        ax.plot(p[:, 0], p[:, 1], lw=0.5, color="0.4", alpha=0.6)
    b = R + r
    ax.axvline(-b, color="r"), ax.axvline(b, color="r", label="small-time accessible band |x| < R + r")
    v = np.linspace(-2, 2, 100)
    ax.plot(b - v * horizon * (v < 0), v, "k--", lw=1, label=f"drifts into the band within {horizon:g} s")
    ax.plot(-b - v * horizon * (v > 0), v, "k--", lw=1)
    ax.set(xlabel="$x_w$", ylabel=r"$\dot x_w$", xlim=(-3, 3), ylim=(-2, 2),
           title="Sampled accessible states (shaded: random pushes change the outcome)")
    ax.legend(loc="lower left", fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "nonprehensile_accessible.png", dpi=120)
    plt.close(fig)


def fig_workspace(out: Path, R=1.0, r=0.8):
    alphas = np.linspace(0, np.pi / 2 - 0.02, 9)
    num = [disk_workspace_radii(R, r, a).controllable for a in alphas]
    aa = np.linspace(0, np.pi / 2, 200)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(aa, [seed_radii(R, r, a)["controllable_printed"] for a in aa], "r--",
            label=r"seed: $(R^2-r^2\cos\alpha)^{1/2}+r\sin\alpha$")
    ax.plot(aa, [seed_radii(R, r, a)["controllable_corrected"] for a in aa], "k-",
            label=r"$(R^2-r^2\cos^2\alpha)^{1/2}+r\sin\alpha$")
    ax.plot(alphas, num, "bo", label="numerical (contact geometry + positive spanning)")
    ax.axhline(R + r, color="g", lw=0.8, label="small-time accessible radius R + r")
    ax.set(xlabel=r"friction angle $\alpha$", ylabel="locally controllable radius", title=f"R = {R}, r = {r}")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "nonprehensile_workspace.png", dpi=120)
    plt.close(fig)


def fig_3r_path(out: Path, robot, qi, qg, obstacles, margin=0.02):
    res = plan(robot, qi, qg, obstacles, margin=margin)
    fig, ax = plt.subplots(figsize=(6, 6))
    for P in obstacles:
        G = grow(P, margin)
        ax.fill(G[:, 0], G[:, 1], color="0.85")
        ax.fill(P[:, 0], P[:, 1], color="0.5")
    th = inverse(robot, res.path, xp=np)
    segs = link_segments(robot, th)
    for k in range(0, len(segs), max(1, len(segs) // 12)):
        for j, col in enumerate(["#3182bd", "#6baed6", "#e6550d"]):
            ax.plot(segs[k, j, :, 0], segs[k, j, :, 1], color=col, lw=1.5 if j == 2 else 0.8, alpha=0.7)
    ax.plot(res.path[:, 0], res.path[:, 1], "k.", ms=2, label="link-3 COM")
    for j in (0, -1):
        for i, col in enumerate(["#3182bd", "#6baed6", "#e6550d"]):
            ax.plot(segs[j, i, :, 0], segs[j, i, :, 1], color=col, lw=3)
    ax.set_aspect("equal")
    ax.set(title=f"{len(res.segments)}-segment path ({res.expanded} expansions), obstacles grown by {margin} m")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "nonprehensile_3r_path.png", dpi=120)
    plt.close(fig)
    return res


def fig_trajopt(out: Path):
    """SLSQP convergence on the one-joint throwing task: exact JAX Jacobians vs finite differences."""
    from .trajopt import ThrowTask, optimise, reference_goal

    task = ThrowTask()
    goal = reference_goal(task, np.array([3.0, 4, 5, 6, 7, 8]))
    runs = [optimise(task, goal, np.full(task.n_knots, 6.0), exact=e) for e in (True, False)]
    fig, axs = plt.subplots(1, 3, figsize=(11, 3.4))
    for r, st in zip(runs, ["b-o", "r--s"]):
        h = r["history"]
        lab = f"{r['method']}: {r['nit']} it, {r['nfev']} f-evals, {r['time_s']:.2f} s"
        axs[0].plot(h["objective"], st, ms=3, label=lab)
        axs[1].semilogy(np.maximum(h["goal_error"], 1e-16), st, ms=3)
        axs[2].semilogy(np.maximum(h["max_violation"], 1e-16), st, ms=3)
    axs[0].set(xlabel="SLSQP iteration", ylabel=r"objective $\int\ddot\theta^2/100$")
    axs[1].set(xlabel="SLSQP iteration", ylabel="goal error |final − goal|")
    axs[2].set(xlabel="SLSQP iteration", ylabel="worst ineq. violation (floor 1e-16)")
    axs[0].legend(fontsize=7)
    fig.suptitle("One-joint roll-and-throw: exact JAX Jacobians vs finite differences (same task, same start)")
    fig.tight_layout()
    fig.savefig(out / "nonprehensile_trajopt_convergence.png", dpi=120)
    plt.close(fig)
    return runs


def main(argv=None):
    out = Path((argv or sys.argv[1:] or ["docs/figures"])[0])
    out.mkdir(parents=True, exist_ok=True)
    only = (argv or sys.argv[1:])[1:] if len(argv or sys.argv[1:]) > 1 else ["accessible", "workspace", "3r", "trajopt"]
    if "accessible" in only:
        fig_accessible(out)
    if "workspace" in only:
        fig_workspace(out)
    if "trajopt" in only:
        fig_trajopt(out)
    if "3r" not in only:
        return
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
    from planners import task_3r  # type: ignore

    fig_3r_path(out, *task_3r())


if __name__ == "__main__":
    main()
