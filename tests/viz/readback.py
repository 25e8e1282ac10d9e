"""Reading a recording back with rerun's own Python API (``rerun.chunk.RrdReader``)."""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rerun.chunk import RrdReader


@dataclass(frozen=True)
class Row:
    entity: str
    timelines: frozenset[str]
    trial: int | None
    values: dict[str, Any]  # component column -> this row's value (a list)


def recording_rows(path: Path) -> dict[str, list[Row]]:
    """Every non-static row of the recording, per entity, in file order."""
    out: dict[str, list[Row]] = defaultdict(list)
    for chunk in RrdReader(str(path)).stream():
        if chunk.is_static:
            continue
        rb = chunk.to_record_batch()
        cols = [n for n in rb.schema.names if ":" in n]
        data = {n: rb.column(n).to_pylist() for n in cols}
        trials = rb.column("trial").to_pylist() if "trial" in rb.schema.names else [None] * rb.num_rows
        for i in range(rb.num_rows):
            out[chunk.entity_path].append(Row(chunk.entity_path, frozenset(chunk.timeline_names), trials[i],
                                              {n: data[n][i] for n in cols if data[n][i] is not None}))
    return dict(out)


def at_trial(rows: dict[str, list[Row]], entity: str, trial: int) -> dict[str, Any]:
    """What the viewer shows for ``entity`` at ``trial``: its last row logged at that trial."""
    hits = [r for r in rows.get(entity, []) if r.trial == trial]
    assert hits, f"{entity} has nothing at trial {trial}"
    return hits[-1].values


def blueprint_rows(path: Path) -> dict[str, dict[str, Any]]:
    """The default blueprint: blueprint entity -> component column -> value."""
    reader = RrdReader(str(path))
    (store,) = reader.blueprints()
    out: dict[str, dict[str, Any]] = defaultdict(dict)
    for chunk in reader.stream(store=store):
        rb = chunk.to_record_batch()
        for n in rb.schema.names:
            if ":" in n:
                out[chunk.entity_path][n] = rb.column(n).to_pylist()[-1]
    return dict(out)
