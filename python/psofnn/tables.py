"""What the study, sweep and robustness tables share: number formatting, quartiles and CSV files."""
import csv
import io

import numpy as np

__all__ = ["fmt", "quartiles", "csv_text", "write_csv"]


def fmt(value, digits=3):
    """A table cell: '-' for None, yes/no for a bool, a float to ``digits`` significant digits."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (float, np.floating)):
        return "inf" if np.isinf(value) else "nan" if np.isnan(value) else f"{value:.{digits}g}"
    return str(value)


def quartiles(values):
    """q25, median, q75 by linear interpolation (numpy's default); when a value is infinite (a faulted
    run's ratio, a settling time that never came) every quartile takes the nearest rank instead, so that
    none is a nan or an interpolation with inf."""
    v = np.asarray(values, dtype=float)
    method = "linear" if np.all(np.isfinite(v)) else "nearest"
    return tuple(float(q) for q in np.percentile(v, (25, 50, 75), method=method))


def csv_text(rows, fieldnames=None, **options):
    """CSV of dicts, one row each; columns ``fieldnames`` (default: the first row's keys); options go to
    csv.DictWriter (e.g. restval)."""
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=list(rows[0]) if fieldnames is None else fieldnames, **options)
    writer.writeheader()
    writer.writerows(rows)
    return text.getvalue()


def write_csv(path, rows):
    """Rows of dicts sharing their keys, as csv_text."""
    with open(path, "w", newline="") as f:
        f.write(csv_text(rows))
