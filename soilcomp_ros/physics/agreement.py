"""Agreement of predicted with measured stress, as running (streaming) statistics.

The correlation coefficient r is the figure seed 000 Tables 2-4 report; the bias and RMS
difference say how far off the prediction is.
"""
import math
from dataclasses import dataclass


@dataclass
class RunningAgreement:
    """Running Pearson r, bias and RMS difference of (predicted, measured) pairs.

    Co-moments are updated one pair at a time (Welford), so the statistics are exact and
    numerically stable over long runs without keeping the samples.
    """

    n: int = 0
    mean_predicted: float = 0.0
    mean_measured: float = 0.0
    _m2_predicted: float = 0.0
    _m2_measured: float = 0.0
    _co_moment: float = 0.0
    _sum_sq_diff: float = 0.0

    def add(self, predicted: float, measured: float) -> None:
        """Add one pair of stresses (Pa); NaN or inf raises ValueError."""
        if not (math.isfinite(predicted) and math.isfinite(measured)):
            raise ValueError(f"predicted and measured must be finite, got {predicted!r}, "
                             f"{measured!r}")
        self.n += 1
        dp = predicted - self.mean_predicted
        self.mean_predicted += dp / self.n
        dm = measured - self.mean_measured
        self.mean_measured += dm / self.n
        self._m2_predicted += dp * (predicted - self.mean_predicted)
        self._m2_measured += dm * (measured - self.mean_measured)
        self._co_moment += dp * (measured - self.mean_measured)
        self._sum_sq_diff += (predicted - measured) ** 2

    @property
    def r(self) -> float:
        """Pearson correlation coefficient; NaN with fewer than 2 pairs or no variance."""
        denominator = math.sqrt(self._m2_predicted * self._m2_measured)
        return self._co_moment / denominator if self.n > 1 and denominator > 0 else math.nan

    @property
    def bias(self) -> float:
        """Mean of predicted minus measured (Pa); NaN without pairs."""
        return self.mean_predicted - self.mean_measured if self.n else math.nan

    @property
    def rmse(self) -> float:
        """Root-mean-square of predicted minus measured (Pa); NaN without pairs."""
        return math.sqrt(self._sum_sq_diff / self.n) if self.n else math.nan
