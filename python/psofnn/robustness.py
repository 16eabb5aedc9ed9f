"""Held-out robustness of plans: tables of ``Plan.robustness`` reports (the simulations are C++).

A report is ``Plan.robustness().to_dict()``, plain data that crosses processes: one entry per perturbed case (fault or not and
the section 6 metrics), the number of faulted cases, and the mean and worst over the cases.
"""
from .tables import fmt, write_csv  # write_csv: for the rows of case_rows

__all__ = ["case_rows", "case_table", "summary_row", "write_csv", "SUMMARY_COLUMNS"]

#: Scalar columns of a case and of the mean / worst rows.
SUMMARY_COLUMNS = ("tool_rms_mm", "tool_peak_mm", "jitter_peak_mm", "jitter_rms_mm", "static_error_mm")


def case_rows(report):
    """One flat dict per case: name, faulted, first_fault, fault_time_s, the tool metrics [mm], and how
    the run ended (left to itself: the joints' largest speed over its last 0.1 s and range over its last 0.5 s, a fault in its run-on,
    their largest excursion beyond a limit)."""
    rows = []
    for case in report["cases"]:
        m = case["metrics"]
        row = {"case": case["name"], "faulted": case["faulted"], "first_fault": case["first_fault"],
               "fault_time_s": case["fault_time"] if case["faulted"] else None}
        row.update({key: float(m[key]) for key in SUMMARY_COLUMNS})
        row["max_rms_error_mrad"] = 1e3 * float(max(m["rms_error"]))
        row["end_speed_rad_s"] = float(case["end_speed"])
        row["end_range_rad"] = float(case["end_range"])
        row["run_on_fault"] = case["run_on_fault"]
        row["limit_excess_rad"] = float(case["limit_excess"])
        rows.append(row)
    return rows


def case_table(report, title=None):
    """Markdown: one row per case, then the mean and the worst over the cases."""
    lines = [f"### {title}", ""] if title else []
    lines += ["| case | fault | tool RMS [mm] | tool peak [mm] | jitter peak [mm] | jitter RMS [mm] | "
              "static error [mm] | worst joint RMS [mrad] |", "|" + "---|" * 8]
    for row in case_rows(report):
        fault = f"**{row['first_fault']}** at {row['fault_time_s']:.3g} s" if row["faulted"] else "no"
        lines.append("| " + " | ".join([row["case"], fault] + [fmt(row[k]) for k in SUMMARY_COLUMNS] +
                                       [fmt(row["max_rms_error_mrad"])]) + " |")
    for label in ("mean", "worst"):
        s = report[label]
        lines.append("| " + " | ".join([f"**{label}**", f"{report['faults']} faulted" if label == "mean" else ""] +
                                       [fmt(s[k]) for k in SUMMARY_COLUMNS] + [fmt(1e3 * s["max_rms_error"])]) + " |")
    return "\n".join(lines) + "\n"


def summary_row(method, report):
    """Per method: cases, faulted cases and the mean / worst of the tool metrics."""
    row = {"method": method, "cases": len(report["cases"]), "held_out_faults": report["faults"]}
    for label in ("mean", "worst"):
        for key in SUMMARY_COLUMNS:
            row[f"{label}_{key}"] = float(report[label][key])
    return row
