"""Health of a friction node's input stream, as its /diagnostics report states it.

A report covers what arrived since the previous one, so a fault (a sequence gap, a
burst of unusable samples, the input falling silent) shows while it lasts and the
report returns to OK once the stream is clean again. Times are the caller's clock in s.
A stream whose sequence or time goes back, or that skips more than `restart_gap`
samples, has restarted: what was computed from it no longer applies.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class HealthReport:
    """One report: `ok` false means WARN, with `message` saying why."""

    ok: bool
    message: str
    values: dict[str, int | str]


@dataclass
class StreamHealth:
    """Counts batches, sequence gaps and unusable samples; detects silence."""

    silent_after_s: float
    restart_gap: int | None = None
    """A gap of more samples than this is a restart (None: gaps never are)."""
    totals: dict[str, int] = field(default_factory=lambda: dict.fromkeys(
        ('batches', 'samples', 'sequence_gaps', 'lost_samples', 'unusable_samples',
         'stream_restarts'), 0))
    _since_report: dict[str, int] = field(default_factory=dict)
    _expected_sequence: int | None = None
    _last_stamp_s: float | None = None
    _last_input_s: float | None = None

    def restart(self) -> None:
        """Forget the expected sequence number and time (the stage was rebuilt)."""
        self._expected_sequence = None
        self._last_stamp_s = None

    def add(self, now_s: float, first_sequence: int, count: int, unusable: int = 0,
            stamp_s: float | None = None) -> str:
        """Count a batch of `count` samples, `unusable` of them, first stamped `stamp_s`,
        and any gap before it. Returns why the stream restarted here, or ''."""
        counts = {'batches': 1, 'samples': count, 'unusable_samples': unusable}
        expected, last_stamp = self._expected_sequence, self._last_stamp_s
        restarted = ''
        if expected is not None and first_sequence != expected:
            counts['sequence_gaps'] = 1
            counts['lost_samples'] = max(0, first_sequence - expected)
            if first_sequence < expected:
                restarted = f'sequence went back from {expected} to {first_sequence}'
            elif self.restart_gap is not None and first_sequence - expected > self.restart_gap:
                restarted = f'{first_sequence - expected} samples lost'
        if not restarted and stamp_s is not None and last_stamp is not None \
                and stamp_s < last_stamp:
            restarted = f'time went back {last_stamp - stamp_s:.3f} s'
        counts['stream_restarts'] = int(bool(restarted))
        for key, value in counts.items():
            self.totals[key] += value
            self._since_report[key] = self._since_report.get(key, 0) + value
        self._expected_sequence = first_sequence + count
        self._last_stamp_s = stamp_s
        self._last_input_s = now_s
        return restarted

    def report(self, now_s: float) -> HealthReport:
        """The state since the previous report; starts a new reporting interval."""
        recent, self._since_report = self._since_report, {}
        silence = None if self._last_input_s is None else now_s - self._last_input_s
        problems = []
        if silence is None:
            problems.append('no input yet')
        elif silence > self.silent_after_s:
            problems.append(f'no input for {silence:.1f} s')
        if recent.get('sequence_gaps'):
            problems.append(f'{recent["sequence_gaps"]} sequence gap(s), '
                            f'{recent["lost_samples"]} sample(s) lost')
        if recent.get('stream_restarts'):
            problems.append(f'input stream restarted {recent["stream_restarts"]} time(s)')
        if recent.get('unusable_samples'):
            problems.append(f'{recent["unusable_samples"]} of {recent["samples"]} samples '
                            'unusable')
        values: dict[str, int | str] = {
            **self.totals, 'input_silence_s': '' if silence is None else f'{silence:.3f}'}
        return HealthReport(not problems, '; '.join(problems) or 'processing', values)
