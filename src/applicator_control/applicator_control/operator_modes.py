"""The operator's modes and requests, without ROS: what the driver may ask of the controller.

* `automatic`: the law of report §3.2 switches the applicator;
* `advisory`: the law runs and says where it would treat; the commands stay OFF;
* `off`: no application at all (a manual blast is refused too).

A mode request carries an id: a request whose id was already answered is answered again
with the first answer and not applied twice (a client retrying after a lost response).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from enum import StrEnum

from applicator_control.errors import ConfigurationError, UnknownNameError

MAX_BLAST_S = 10.0
"""s; the longest manual blast one press may ask for."""
REMEMBERED_REQUESTS = 256
"""Mode request ids kept to answer a repeated request with its first answer."""


class Mode(StrEnum):
    """Who switches the applicator."""

    AUTOMATIC = 'automatic'
    ADVISORY = 'advisory'
    OFF = 'off'


def parse_mode(name: object) -> Mode:
    """The mode called `name` (any case, spaces ignored); UnknownNameError otherwise."""
    try:
        return Mode(str(name).strip().lower())
    except ValueError:
        raise UnknownNameError(
            f'unknown mode {name!r}: choose one of {", ".join(m.value for m in Mode)}'
        ) from None


@dataclass(frozen=True)
class BlastConfig:
    """A manual blast: ON for `duration_s` from the press; each ON's lease at most
    `lease_s` ahead, so a controller that stops renewing it stops the blast."""

    duration_s: float = 5.0
    lease_s: float = 0.5

    def __post_init__(self) -> None:
        if not 0.0 < self.duration_s <= MAX_BLAST_S:
            raise ConfigurationError(
                f'manual blast duration {self.duration_s} s must be in (0, {MAX_BLAST_S}] s')
        if not self.lease_s > 0.0:
            raise ConfigurationError('manual blast lease must be > 0 s')


@dataclass(frozen=True)
class RequestResult:
    """The answer to one operator request."""

    success: bool
    message: str
    mode: Mode
    duplicate: bool = False


class RequestLedger:
    """Answers of the newest mode requests by id, so none is applied twice."""

    def __init__(self, size: int = REMEMBERED_REQUESTS) -> None:
        self._size = size
        self._answers: OrderedDict[int, RequestResult] = OrderedDict()
        self.last_id = 0

    def answered(self, request_id: int) -> RequestResult | None:
        """The first answer to `request_id`, marked duplicate, or None if it is new.
        Id 0 means "no id": such a request is never taken for a repeat."""
        first = self._answers.get(request_id) if request_id else None
        if first is None:
            return None
        return RequestResult(first.success, first.message, first.mode, duplicate=True)

    def remember(self, request_id: int, result: RequestResult) -> None:
        if request_id:
            self._answers[request_id] = result
            self.last_id = request_id
            while len(self._answers) > self._size:
                self._answers.popitem(last=False)


@dataclass
class OperatorCounts:
    """Every request the operator made, by outcome (shown on /diagnostics)."""

    mode_changes: int = 0
    mode_requests: int = 0
    duplicate_requests: int = 0
    rejected_requests: int = 0
    blast_presses: int = 0
    blasts_refused: int = 0
