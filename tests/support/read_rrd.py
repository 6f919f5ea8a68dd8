"""Reads a recording back with Rerun's own reader and prints what the tests check, as JSON.

Usage: python read_rrd.py FILE.rrd
Output: for every entity, its static and temporal row counts; every scalar series as
(step, value), or (time, value) where there is no step; every bar chart as (step, values); the logged particle frames (step and
positions; in space also the 3D frames and the slab's); the labels of the contact halos per step; the static components (class ids, radii, boundary strips, the y-up transform); the
text log lines.
"""

import json
import math
import sys

from rerun.experimental import RrdReader


def column(batch, name):
    return batch.column(batch.schema.get_field_index(name)).to_pylist()


def seconds_column(batch, name):
    """A duration timeline in seconds; durations to the nanosecond (adaptive steps) do not fit
    Python's timedelta, so they are read as integers."""
    import pyarrow as pa

    array = batch.column(batch.schema.get_field_index(name))
    if pa.types.is_duration(array.type):
        # Dividing (correctly rounded) keeps whole seconds exact: 30000000000 ns is 30.0 s.
        per_second = {"s": 1, "ms": 1e3, "us": 1e6, "ns": 1e9}[array.type.unit]
        return [None if v is None else v / per_second for v in array.cast(pa.int64()).to_pylist()]
    return array.to_pylist()


def main(path):
    entities = {}
    series = {}
    frames = []
    frames3d = []
    slab = []
    halos = []
    static = {}
    timelines = set()
    texts = {}
    bars = {}
    for chunk in RrdReader(path).stream().to_chunks():
        entity = chunk.entity_path
        timelines.update(chunk.timeline_names)
        batch = chunk.to_record_batch()
        names = batch.schema.names
        counts = entities.setdefault(entity, {"static_rows": 0, "temporal_rows": 0})
        if chunk.is_static:
            counts["static_rows"] += batch.num_rows
            for name in names:
                if name.startswith("rerun."):
                    continue
                # Later static rows replace earlier ones, as in the viewer.
                static.setdefault(entity, {})[name] = column(batch, name)[-1]
            continue
        counts["temporal_rows"] += batch.num_rows
        steps = column(batch, "step") if "step" in names else [None] * batch.num_rows
        # Simulation time, or the rescaled time t/n of a comparison over n.
        time_name = next((t for t in ("sim_time", "rescaled_time") if t in names), None)
        times = seconds_column(batch, time_name) if time_name else [None] * batch.num_rows
        if "Scalars:scalars" in names:
            values = column(batch, "Scalars:scalars")
            entry = series.setdefault(entity, [])
            # Keyed by step; comparisons, whose runs have different steps, by time.
            keys = steps if "step" in names else times
            for key, value in zip(keys, values):
                value = value[0] if isinstance(value, list) else value
                # JSON has no infinities: the closest distance of particles that do not
                # interact is one, and reads back as null.
                entry.append([key, value if value is None or math.isfinite(value) else None])
        if "BarChart:values" in names:
            entry = bars.setdefault(entity, [])
            for step, value in zip(steps, column(batch, "BarChart:values")):
                entry.append([step, value[0]["buffer"]])
        if "TextLog:text" in names:
            texts.setdefault(entity, []).extend(column(batch, "TextLog:text"))
        if "Points3D:positions" in names and entity == "/space/particles":
            for step, positions in zip(steps, column(batch, "Points3D:positions")):
                frames3d.append({"step": step, "positions": positions})
        if "Points2D:positions" in names and entity == "/slab/plane/particles":
            for step, positions in zip(steps, column(batch, "Points2D:positions")):
                slab.append({"step": step, "positions": positions})
        if "Points2D:labels" in names or "Points3D:labels" in names:
            if entity in ("/world/domain/contacts", "/space/contacts"):
                kind = "Points2D" if "Points2D:labels" in names else "Points3D"
                for step, labels in zip(steps, column(batch, kind + ":labels")):
                    halos.append({"entity": entity, "step": step, "labels": labels or []})
        if "Points2D:positions" in names and entity == "/world/domain/particles":
            for step, time, positions in zip(steps, times, column(batch, "Points2D:positions")):
                frames.append({"step": step, "sim_time": time, "positions": positions})
    for entry in series.values():
        entry.sort(key=lambda row: row[0])
    for logged in (frames, frames3d, slab):
        logged.sort(key=lambda frame: frame["step"])
    json.dump(
        {
            "entities": entities,
            "series": series,
            "bars": bars,
            "frames": frames,
            "frames3d": frames3d,
            "slab": slab,
            "halos": halos,
            "static": static,
            "timelines": sorted(timelines),
            "texts": texts,
        },
        sys.stdout,
        default=str,
    )


if __name__ == "__main__":
    main(sys.argv[1])
