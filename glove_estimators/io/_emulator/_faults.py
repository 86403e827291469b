"""Fault injection: which framing fault or error reply hits a record, and the log of what was hit."""

from __future__ import annotations

from dataclasses import dataclass

from ..protocols import _cyberglove as cyberglove

FRAMING_FAULTS = ("insert", "drop", "duplicate")


def apply_framing_fault(record: bytes, kind: str, index: int, byte: int = 0) -> bytes:
    """The bytes of ``record`` after one framing fault (the fault model of :doc:`/protocols`).

    Parameters
    ----------
    record : bytes
    kind : {"insert", "drop", "duplicate"}
        ``insert`` puts ``byte`` in before ``record[index]``, inside the record
        (``index`` in 1..len-1); ``drop`` loses ``record[index]``;
        ``duplicate`` sends ``record[index]`` twice.
    index : int
    byte : int, default=0
        The inserted byte.

    Examples
    --------
    >>> apply_framing_fault(b"G12\\0", "insert", 3, ord("x"))
    b'G12x\\x00'
    >>> apply_framing_fault(b"G12\\0", "drop", 0), apply_framing_fault(b"G12\\0", "duplicate", 3)
    (b'12\\x00', b'G12\\x00\\x00')
    """
    if kind == "insert":
        if not 1 <= index < len(record):
            raise ValueError(f"an inserted byte lands inside the record: index 1..{len(record) - 1}, got {index}")
        return record[:index] + bytes([byte]) + record[index:]
    if not 0 <= index < len(record):
        raise ValueError(f"index must be in 0..{len(record) - 1}, got {index}")
    if kind == "drop":
        return record[:index] + record[index + 1:]
    if kind == "duplicate":
        return record[:index + 1] + record[index:]
    raise ValueError(f"kind must be one of {', '.join(FRAMING_FAULTS)}, got {kind!r}")


@dataclass(frozen=True)
class FaultConfig:
    """Random faults the emulator injects, as probabilities per record.

    At most one fault hits a record, the fault model of :doc:`/protocols`.

    Parameters
    ----------
    insert_rate, drop_rate, duplicate_rate : float, default=0
        Probability that a record gets a garbage byte inserted, loses a byte,
        or has a byte sent twice (see :func:`apply_framing_fault`).
    error_rate : float, default=0
        Probability that a record is replaced by an error reply (CyberGlove I/II only).
    error_code : str, default="?"
        The code of those error replies.

    Examples
    --------
    >>> FaultConfig(insert_rate=0.01, drop_rate=0.01).total_rate
    0.02
    """

    insert_rate: float = 0.0
    drop_rate: float = 0.0
    duplicate_rate: float = 0.0
    error_rate: float = 0.0
    error_code: str = "?"

    def __post_init__(self):
        rates = (self.insert_rate, self.drop_rate, self.duplicate_rate, self.error_rate)
        if min(rates) < 0 or sum(rates) > 1:
            raise ValueError(f"fault rates must be >= 0 and add up to at most 1, got {rates}")
        if self.error_code not in cyberglove.ERROR_MEANINGS:
            raise ValueError(f"unknown error code {self.error_code!r}; known: {', '.join(cyberglove.ERROR_MEANINGS)}")

    @property
    def total_rate(self) -> float:
        """Probability that a record is hit by any fault."""
        return self.insert_rate + self.drop_rate + self.duplicate_rate + self.error_rate


@dataclass(frozen=True)
class FaultEvent:
    """One entry of the emulator's fault log.

    Attributes
    ----------
    sequence : int
        The record's sequence number: the emulator numbers every sample it
        takes (streamed or polled) from 0.
    kind : str
        ``"insert"``, ``"drop"``, ``"duplicate"``, ``"error_reply"`` or ``"overrun"``.
    index, byte : int
        Where the framing fault hit and the inserted byte; -1 when not applicable.
    damaged : bool
        Whether the record is lost to a reader. False only for the faults that
        leave it intact beside a stray byte (``record_survives`` of the protocol).
    """

    sequence: int
    kind: str
    index: int = -1
    byte: int = -1
    damaged: bool = True


class FaultInjector:
    """Draws at most one fault per record and logs it.

    Parameters
    ----------
    faults : FaultConfig
    rng : numpy.random.Generator
    model : glove model
        Its ``survives(record, faulted)`` and ``error_record(code, polled)``.
    log : list
        Where the :class:`FaultEvent` entries go.
    """

    def __init__(self, faults: FaultConfig, rng, model, log: list):
        self.faults, self._rng, self._model, self._log = faults, rng, model, log

    def apply(self, record: bytes, sequence: int, polled: bool) -> bytes:
        """The bytes sent for ``record``: itself, a framing fault of it, or an error reply."""
        faults = self.faults
        if faults.total_rate == 0:
            return record
        draw = self._rng.random()
        for kind, rate in zip(FRAMING_FAULTS, (faults.insert_rate, faults.drop_rate, faults.duplicate_rate)):
            if draw < rate:
                index = int(self._rng.integers(1 if kind == "insert" else 0, len(record)))
                byte = int(self._rng.integers(0, 256)) if kind == "insert" else -1
                faulted = apply_framing_fault(record, kind, index, max(byte, 0))
                self._log.append(FaultEvent(sequence, kind, index, byte,
                                            damaged=not self._model.survives(record, faulted)))
                return faulted
            draw -= rate
        if draw < faults.error_rate:
            self._log.append(FaultEvent(sequence, "error_reply"))
            return self._model.error_record(faults.error_code, polled)
        return record
