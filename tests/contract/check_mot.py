#!/usr/bin/env python3
"""Checks a fit's curves.mot with OpenSim's own readers.

    check_mot.py CURVES.mot

Loads the file with opensim.TimeSeriesTable and with opensim.Storage (the two readers
OpenSim's tools use) and checks, for each: 101 rows (0..100 % of the gait cycle), the
column labels (time first for Storage; percent_gait_cycle, then four columns per fitted leg,
hip_flexion_SIDE_recorded_deg, hip_flexion_SIDE_device_deg, knee_flexion_SIDE_recorded_deg,
knee_flexion_SIDE_device_deg), the file in degrees, a time column that starts at 0 and
increases, and every value finite. Exits 0 when it all holds, else 1 with a message per
failed check (2 when the file cannot be read at all).
"""

import math
import re
import sys

ROWS = 101
LEG_COLUMNS = [
    "hip_flexion_{side}_recorded_deg",
    "hip_flexion_{side}_device_deg",
    "knee_flexion_{side}_recorded_deg",
    "knee_flexion_{side}_device_deg",
]


def expected_labels(labels):
    """The labels a curves.mot must have, given the sides its labels name (left first)."""
    sides = [s for s in ("left", "right") if any(f"_{s}_" in label for label in labels)]
    columns = ["percent_gait_cycle"]
    for side in sides:
        columns += [c.format(side=side) for c in LEG_COLUMNS]
    return sides, columns


def check_table(path, opensim, problems):
    table = opensim.TimeSeriesTable(path)
    labels = list(table.getColumnLabels())
    sides, expected = expected_labels(labels)
    if not sides:
        problems.append(f"TimeSeriesTable: no leg's columns among {labels}")
    if labels != expected:
        problems.append(f"TimeSeriesTable: columns {labels}, expected {expected}")
    if table.getNumRows() != ROWS:
        problems.append(f"TimeSeriesTable: {table.getNumRows()} rows, expected {ROWS}")
    if table.getNumColumns() != len(labels):
        problems.append("TimeSeriesTable: the column count differs from the labels")
    if (
        not table.hasTableMetaDataKey("inDegrees")
        or table.getTableMetaDataString("inDegrees") != "yes"
    ):
        problems.append("TimeSeriesTable: the file does not say inDegrees=yes")
    times = list(table.getIndependentColumn())
    check_time(times, "TimeSeriesTable", problems)
    for k, label in enumerate(labels):
        column = table.getDependentColumnAtIndex(k)
        values = [column[i] for i in range(column.size())]
        bad = [i for i, v in enumerate(values) if not math.isfinite(v)]
        if bad:
            problems.append(f"TimeSeriesTable: {label} is not finite at rows {bad[:5]}")
        if label == "percent_gait_cycle" and values != [float(j) for j in range(ROWS)]:
            problems.append("TimeSeriesTable: percent_gait_cycle is not 0, 1, ..., 100")
    return expected


def check_storage(path, opensim, expected, problems):
    storage = opensim.Storage(path)
    names = storage.getColumnLabels()
    labels = [names.get(i) for i in range(names.getSize())]
    if labels != ["time"] + expected:
        problems.append(f"Storage: columns {labels}, expected {['time'] + expected}")
    if storage.getSize() != ROWS:
        problems.append(f"Storage: {storage.getSize()} rows, expected {ROWS}")
    if not storage.isInDegrees():
        problems.append("Storage: the file is not read as in degrees")
    times = opensim.ArrayDouble()
    storage.getTimeColumn(times)
    check_time([times.get(i) for i in range(times.getSize())], "Storage", problems)
    for label in expected:
        column = opensim.ArrayDouble()
        storage.getDataColumn(label, column)
        values = [column.get(i) for i in range(column.getSize())]
        if len(values) != ROWS:
            problems.append(f"Storage: {label} has {len(values)} values, expected {ROWS}")
        bad = [i for i, v in enumerate(values) if not math.isfinite(v)]
        if bad:
            problems.append(f"Storage: {label} is not finite at rows {bad[:5]}")


def check_time(times, reader, problems):
    if not times or times[0] != 0.0:
        problems.append(f"{reader}: time does not start at 0")
    if any(not math.isfinite(t) for t in times):
        problems.append(f"{reader}: a time is not finite")
    if any(b <= a for a, b in zip(times, times[1:])):
        problems.append(f"{reader}: time does not increase row by row")


def main(argv):
    if len(argv) != 2:
        print("usage: check_mot.py CURVES.mot", file=sys.stderr)
        return 2
    path = argv[1]
    try:
        import opensim  # noqa: PLC0415 (a clear message when the venv lacks it)
    except ImportError as e:
        print(f"check_mot.py: cannot import opensim ({e}): pip install -r tests/contract/requirements.txt", file=sys.stderr)
        return 2
    # OpenSim logs to opensim.log in the working directory by default: keep the tree clean.
    opensim.Logger.removeFileSink()
    problems = []
    try:
        expected = check_table(path, opensim, problems)
        check_storage(path, opensim, expected, problems)
    except Exception as e:  # OpenSim raises its own exception types for unreadable files
        print(f"check_mot.py: {path}: OpenSim cannot read it: {e}", file=sys.stderr)
        return 2
    if problems:
        for p in problems:
            print(f"check_mot.py: {path}: {p}", file=sys.stderr)
        return 1
    print(f"check_mot.py: {path}: OpenSim reads it: {ROWS} rows, columns as expected, values finite")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
