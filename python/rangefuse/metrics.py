"""Scores of estimates against truth, as the papers report them.

Every metric takes ``(truth, estimate, ...)`` in that order, with options as
keywords. A pair with a NaN on either side is excluded, and relative metrics
also exclude pairs with truth <= 0; ``return_counts=True`` (alias ``return_count``) gives the number of
pairs used beside the value.
"""

from ._core import metrics as _metrics

accuracy = _metrics.accuracy
binned_mae = _metrics.binned_mae
covariance = _metrics.covariance
covariance_ellipse = _metrics.covariance_ellipse
ellipse_axes = _metrics.ellipse_axes
delta_abs = _metrics.delta_abs
delta_ratio = _metrics.delta_ratio
derr = _metrics.derr
mae = _metrics.mae
mre = _metrics.mre
r2 = _metrics.r2
rmse = _metrics.rmse
spearman = _metrics.spearman

__all__ = [
    "accuracy",
    "binned_mae",
    "covariance",
    "covariance_ellipse",
    "ellipse_axes",
    "delta_abs",
    "delta_ratio",
    "derr",
    "mae",
    "mre",
    "r2",
    "rmse",
    "spearman",
]
