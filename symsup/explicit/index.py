"""State identification: state rows as mixed-radix codes in one or more 64-bit words, and code → index maps.

With c_v = x_v − low_v ∈ 0..size_v−1, the variables are split, in model order, into groups whose radix product
stays below 2^``word_bits``; a group's word is Σ_v c_v·w_v with w_v = Π of the sizes of the later variables of
the group (the first variable most significant). One word when the whole code space fits (the single-word case
of every plain-automata product below 2^63 states); otherwise as many words as needed, so the size of the code
space never limits what can be enumerated.

Three maps from codes to indices 0, 1, 2, … (in order of discovery):

- :class:`DenseIndex`: one word, a dense ``int32`` array over the whole code space (small spaces);
- :class:`SortedIndex`: sorted keys with their indices, located by binary search; the key is the word itself
  for one word, else a 64-bit hash of the words, checked against the stored words (hash collisions are
  resolved, not assumed away).
"""
from __future__ import annotations

import numpy as np

WORD_BITS = 63
DENSE_INDEX_LIMIT = 1 << 27  # code spaces below this use a DenseIndex (at most 512 MiB of int32)


class StateCoder:
    """The word layout of the state rows of variables with domains ``low + 0..size−1``."""

    def __init__(self, low: np.ndarray, size: np.ndarray, word_bits: int = WORD_BITS) -> None:
        self.low = np.asarray(low, dtype=np.int64)
        self.size = np.asarray(size, dtype=np.int64)
        limit = 1 << word_bits
        groups: list[list[int]] = []
        span = limit
        for v, s in enumerate(self.size.tolist()):
            if s > limit:
                raise ValueError(f"variable {v} has {s} values, more than a {word_bits}-bit word holds")
            if span * s >= limit:
                groups.append([])
                span = 1
            groups[-1].append(v)
            span *= s
        if not groups:
            groups = [[]]
        self.groups = [np.array(g, dtype=np.int64) for g in groups]
        self.word = np.zeros(len(self.size), dtype=np.int64)
        self.weight = np.zeros(len(self.size), dtype=np.int64)
        self.spans: list[int] = []  # per word: the number of codes (product of its variables' sizes)
        for k, g in enumerate(groups):
            w = 1
            for v in reversed(g):
                self.word[v], self.weight[v] = k, w
                w *= int(self.size[v])
            self.spans.append(w)

    @property
    def words(self) -> int:
        return len(self.groups)

    @property
    def space(self) -> int:
        """The number of codes: Π size_v."""
        out = 1
        for s in self.spans:
            out *= s
        return out

    def encode(self, rows: np.ndarray) -> np.ndarray:
        """``int64[len(rows), words]``."""
        out = np.zeros((rows.shape[0], self.words), dtype=np.int64)
        for k, g in enumerate(self.groups):
            if len(g):
                out[:, k] = (rows[:, g].astype(np.int64) - self.low[g]) @ self.weight[g]
        return out

    def decode(self, codes: np.ndarray, dtype: np.dtype) -> np.ndarray:
        """The rows of ``codes`` (inverse of :meth:`encode`)."""
        out = np.empty((codes.shape[0], len(self.size)), dtype=dtype)
        for k, g in enumerate(self.groups):
            if len(g):
                out[:, g] = codes[:, k, None] // self.weight[g] % self.size[g] + self.low[g]
        return out


def hash_words(codes: np.ndarray) -> np.ndarray:
    """A 64-bit hash (``int64``) of each row of ``codes``: splitmix64's finaliser folded over the words."""
    h = np.full(codes.shape[0], 0x9E3779B97F4A7C15, dtype=np.uint64)
    for k in range(codes.shape[1]):
        z = h ^ codes[:, k].view(np.uint64)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        h = z ^ (z >> np.uint64(31))
    return h.view(np.int64)


class DenseIndex:
    """Codes (one word) → indices through ``int32[space]``, −1 for codes not seen yet."""

    bytes_per_state = 0  # the array is allocated up front (4 bytes per code)

    def __init__(self, space: int) -> None:
        self.dense = np.full(space, -1, dtype=np.int32)
        self.count = 0

    def lookup(self, codes: np.ndarray) -> np.ndarray:
        """Indices of ``codes`` (``int64[n, 1]``), −1 where unseen."""
        return self.dense[codes[:, 0]].astype(np.int64)

    def insert(self, codes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(indices of ``codes``, positions in ``codes`` of the first occurrence of each new code, in the order
        of their new indices); new codes get the next indices."""
        idx = self.lookup(codes)
        unseen = np.flatnonzero(idx < 0)
        if not len(unseen):
            return idx, unseen
        fresh, first, inverse = np.unique(codes[unseen, 0], return_index=True, return_inverse=True)
        self.dense[fresh] = np.arange(self.count, self.count + len(fresh), dtype=np.int32)
        idx[unseen] = self.count + inverse
        self.count += len(fresh)
        return idx, unseen[first]


class SortedIndex:
    """Codes → indices through sorted keys (the word itself for one word, else :func:`hash_words`)."""

    def __init__(self, words: int) -> None:
        self.exact = words == 1
        self.keys = np.empty(0, dtype=np.int64)
        self.index = np.empty(0, dtype=np.int64)
        self.codes = np.empty((0, words), dtype=np.int64)  # by index, to check hashed keys (empty if exact)
        self.count = 0
        # keys and indices, doubled transiently by np.insert; the stored words when hashed
        self.bytes_per_state = 32 + (0 if self.exact else 8 * words)

    @classmethod
    def of(cls, codes: np.ndarray) -> SortedIndex:
        """The index of the distinct ``codes``: ``codes[i]`` ↦ i."""
        out = cls(codes.shape[1])
        keys = out._key(codes)
        order = np.argsort(keys, kind="stable")
        out.keys, out.index, out.count = keys[order], order.astype(np.int64), len(codes)
        if not out.exact:
            out.codes = codes
        return out

    def _key(self, codes: np.ndarray) -> np.ndarray:
        return codes[:, 0] if self.exact else hash_words(codes)

    def lookup(self, codes: np.ndarray) -> np.ndarray:
        """Indices of ``codes``, −1 where unseen."""
        return self._find(codes, self._key(codes))

    def _find(self, codes: np.ndarray, keys: np.ndarray) -> np.ndarray:
        n = len(self.keys)
        out = np.full(len(codes), -1, dtype=np.int64)
        if n == 0:
            return out
        pos = np.searchsorted(self.keys, keys)
        todo = np.arange(len(codes))
        while len(todo):  # walk the run of equal keys until the words match (one step unless hashes collide)
            p = pos[todo]
            hit = p < n
            hit[hit] = self.keys[p[hit]] == keys[todo[hit]]
            todo, p = todo[hit], p[hit]
            cand = self.index[p]
            same = np.ones(len(todo), dtype=bool) if self.exact else \
                (self.codes[cand] == codes[todo]).all(axis=1)
            out[todo[same]] = cand[same]
            todo = todo[~same]
            pos[todo] += 1
        return out

    def insert(self, codes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """As :meth:`DenseIndex.insert`."""
        keys = self._key(codes)
        idx = self._find(codes, keys)
        pending = np.flatnonzero(idx < 0)
        firsts = []
        base = self.count
        while len(pending):  # one round per colliding hash among the new codes (one round when exact)
            _, first, inverse = np.unique(keys[pending], return_index=True, return_inverse=True)
            rep = pending[first]
            same = np.ones(len(pending), dtype=bool) if self.exact else \
                (codes[pending] == codes[rep[inverse]]).all(axis=1)
            idx[pending[same]] = self.count + inverse[same]
            firsts.append(rep)
            self.count += len(rep)
            pending = pending[~same]
        if self.count == base:
            return idx, np.empty(0, dtype=np.int64)
        fresh = np.concatenate(firsts)
        new_keys, new_index = keys[fresh], idx[fresh]
        order = np.argsort(new_keys, kind="stable")
        at = np.searchsorted(self.keys, new_keys[order])
        self.keys = np.insert(self.keys, at, new_keys[order])
        self.index = np.insert(self.index, at, new_index[order])
        if not self.exact:
            self.codes = np.concatenate([self.codes, codes[fresh]])
        return idx, fresh


def make_index(coder: StateCoder, max_bytes: int) -> DenseIndex | SortedIndex:
    """A dense index when the code space is one word, below :data:`DENSE_INDEX_LIMIT` and a quarter of
    ``max_bytes``; else a sorted one."""
    space = coder.space
    if coder.words == 1 and space <= DENSE_INDEX_LIMIT and 4 * space <= max_bytes // 4:
        return DenseIndex(space)
    return SortedIndex(coder.words)
