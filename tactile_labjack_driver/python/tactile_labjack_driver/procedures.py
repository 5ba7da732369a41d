"""The calibration procedures, as functions of readings: bias and noise threshold (the
paper's Table I), the volts-to-newtons scale fit, and the coin procedure for first-touch
sensitivity. The command line (`cli.py`) only feeds them readings and prompts."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

G = 9.80665  # m/s^2, standard gravity: masses to newtons

# Euro coin masses in grams (European Central Bank).
EURO_COINS_G = {
    "1c": 2.30,
    "2c": 3.06,
    "5c": 3.92,
    "10c": 4.10,
    "20c": 5.74,
    "50c": 7.80,
    "1e": 7.50,
    "2e": 8.50,
}
DEFAULT_COINS = ("1c", "2c", "5c", "10c", "20c", "50c", "1e", "2e", "2e", "2e")

THRESHOLD_RULE = "f_theta = margin x the largest deviation of an unloaded reading from the mean"


@dataclass
class BiasStatistics:
    name: str
    mean: float  # V
    std: float  # V
    max: float  # V, largest reading
    max_deviation: float  # V, largest |reading - mean|
    recommended_threshold: float  # N


def bias_statistics(
    volts: np.ndarray, names: Sequence[str], scales: Sequence[float], margin: float = 2.0
) -> list[BiasStatistics]:
    """Table I per sensor from unloaded readings `volts` (readings x sensors), and the
    recommended noise threshold in N by THRESHOLD_RULE."""
    volts = np.asarray(volts, dtype=float)
    if volts.ndim != 2 or volts.shape[1] != len(names) or volts.shape[0] < 2:
        raise ValueError(f"readings: at least 2 rows of {len(names)} values")
    if not margin >= 1.0:
        raise ValueError("margin: >= 1")
    mean = volts.mean(axis=0)
    deviation = np.abs(volts - mean).max(axis=0)
    return [
        BiasStatistics(
            name=names[i],
            mean=float(mean[i]),
            std=float(volts[:, i].std(ddof=1)),
            max=float(volts[:, i].max()),
            max_deviation=float(deviation[i]),
            recommended_threshold=float(margin * deviation[i] * abs(scales[i])),
        )
        for i in range(len(names))
    ]


@dataclass
class ScaleFit:
    scale: float  # N/V
    bias: float  # V, the reading at zero load
    residuals: list[float]  # N, fitted minus applied
    r_squared: float


def fit_scale(volts: Sequence[float], forces: Sequence[float]) -> ScaleFit:
    """Least-squares line force = scale * (volts - bias) through (reading, applied load)."""
    v = np.asarray(volts, dtype=float)
    f = np.asarray(forces, dtype=float)
    if v.shape != f.shape or v.size < 2 or np.unique(f).size < 2:
        raise ValueError("scale fit: at least two different loads, one reading each")
    if not (np.isfinite(v).all() and np.isfinite(f).all()):
        raise ValueError("scale fit: readings and loads must be finite")
    if np.ptp(v) == 0.0:
        raise ValueError("scale fit: the readings do not change with the load")
    slope, intercept = np.polyfit(v, f, 1)
    fitted = slope * v + intercept
    total = float(((f - f.mean()) ** 2).sum())
    r_squared = 1.0 - float(((f - fitted) ** 2).sum()) / total
    return ScaleFit(float(slope), float(-intercept / slope), list(fitted - f), r_squared)


def coin_masses(coins: Sequence[str]) -> list[tuple[str, float]]:
    """(label, kg) for Euro coin names, for example ["1c", "2e"]."""
    unknown = [c for c in coins if c not in EURO_COINS_G]
    if unknown:
        raise ValueError(f"coins: unknown {unknown}; known {sorted(EURO_COINS_G)}")
    return [(c, EURO_COINS_G[c] * 1e-3) for c in coins]


@dataclass
class LoadTrial:
    label: str  # what was added
    load: float  # N, everything on the sensor
    held: float  # s above the threshold in the last window (the hold time when it passed)
    min_force: float  # N, lowest reading within the windows
    passed: bool  # every window passed
    passes: int = 1  # windows that stayed above the threshold for the hold time
    repeats: int = 1  # windows tried

    @property
    def pass_rate(self) -> float:
        return self.passes / self.repeats


@dataclass
class SensitivityResult:
    threshold: float  # N
    hold: float  # s
    sensitivity: float | None  # N, the smallest load that passed every window; None: none did
    trials: list[LoadTrial]
    repeats: int = 1

    @property
    def last_failing(self) -> float | None:
        """N, the largest load below `sensitivity` that failed a window (the bracket's lower
        end); None if the first load passed."""
        failed = [t.load for t in self.trials if not t.passed]
        return max(failed) if failed else None


def find_sensitivity(
    masses: Sequence[tuple[str, float]],
    add_load: Callable[[str, float], None],
    samples: Callable[[], Iterator[tuple[float, float]]],
    threshold: float,
    hold: float = 30.0,
    settle: float = 2.0,
    progress: Callable[[float], None] | None = None,
    repeats: int = 1,
) -> SensitivityResult:
    """The paper's coin procedure on one sensor, each load tried `repeats` times. Masses are
    added one by one (cumulative); after each, `settle` s of readings are ignored (the hand
    leaves the coin), then `repeats` windows follow, in each of which the reading must stay
    above `threshold` for `hold` s without a single dip. The first load that passes every
    window is the first-touch sensitivity; the loads before it bracket it from below (one
    window near the threshold passes by chance: the paper's single window is repeats=1).
    `samples()` yields (stamp s, force N) from now on; time is what the stamps say, so a
    simulated clock runs the procedure in no time."""
    if not threshold > 0.0 or not hold > 0.0 or not settle >= 0.0:
        raise ValueError("threshold and hold: > 0; settle: >= 0")
    if not masses:
        raise ValueError("masses: at least one")
    if repeats < 1:
        raise ValueError("repeats: at least 1")
    for label, mass in masses:
        if not mass > 0.0:
            raise ValueError(f"masses: {label} must weigh > 0 kg")
    total = 0.0
    trials = []
    for label, mass in masses:
        total += mass * G
        add_load(label, total)
        stream = samples()
        start = None
        min_force = float("inf")
        passes, held = 0, 0.0
        for window in range(repeats):
            held = 0.0
            for stamp, force in stream:
                if start is None:
                    start = stamp + settle
                if stamp < start:
                    continue
                held = stamp - start
                if progress:
                    progress(min(held, hold) + window * hold)
                min_force = min(min_force, force)
                if force <= threshold:
                    start = stamp  # the next window starts after the dip
                    break
                if held >= hold:
                    passes += 1
                    start = stamp
                    break
        passed = passes == repeats
        trials.append(LoadTrial(label, total, held, min_force, passed, passes, repeats))
        if passed:
            return SensitivityResult(threshold, hold, total, trials, repeats)
    return SensitivityResult(threshold, hold, None, trials, repeats)
