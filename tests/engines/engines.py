"""The engines every test of this suite runs on."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import symsup
from symsup.supervisor import Supervisor


@dataclass(frozen=True)
class Engine:
    """``symsup.synthesize`` with one method and its fixed options."""

    name: str
    method: str
    options: dict[str, Any] = field(default_factory=dict)

    def synthesize(self, model: Any, **options: Any) -> Supervisor:
        return symsup.synthesize(model, method=self.method, **{**self.options, **options})


ENGINES = [Engine("explicit", "explicit"), Engine("symbolic-cudd", "symbolic", {"backend": "cudd"}),
           Engine("symbolic-autoref", "symbolic", {"backend": "autoref"})]
