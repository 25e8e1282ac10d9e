"""The latency benchmark's bookkeeping (the figures themselves belong to `grasper bench`)."""

from __future__ import annotations

import pytest

from grasper.rtx.latency import FLOOR_VARIANTS, VARIANTS, latency_summary, run_latency_bench


def test_latency_summary_counts_and_quantiles() -> None:
    s = latency_summary([0.001 * k for k in range(1, 101)])  # 1 .. 100 ms
    assert s["n"] == 100 and s["p50_ms"] == pytest.approx(51.0) and s["max_ms"] == pytest.approx(100.0)
    assert s["p99_ms"] == pytest.approx(100.0) and s["p999_ms"] == pytest.approx(100.0)
    assert s["over_5ms"] == 95 and s["over_10ms"] == 90
    assert latency_summary([]) == {"n": 0}


def test_the_bench_matches_every_reply_to_its_command() -> None:
    out = run_latency_bench(commands=20, load=0, backend="standin", variants=VARIANTS + FLOOR_VARIANTS)
    for name in ("idle", "load0", "load0_vv", "load0_normal", "floor_idle", "floor_load0"):
        reply, trip = out[name]["reply"], out[name]["round_trip"]
        line, compute = out[name]["line"], out[name]["compute"]
        assert reply["n"] == trip["n"] == line["n"] == compute["n"] == 20
        # each reply was written before the client had read it, so the order holds quantile-wise;
        # the bytes were read before the reply was written, and after the client began its write
        assert 0.0 <= reply["p50_ms"] <= trip["p50_ms"] and reply["max_ms"] <= trip["max_ms"]
        assert 0.0 <= line["p50_ms"] <= reply["p50_ms"] and 0.0 <= compute["p50_ms"] <= reply["p50_ms"]
    assert out["load0_vv"]["log_lines"] >= 20  # -vv logged every frame, to its file
    threads = out["idle"]["emulator_threads"]
    assert len(threads) >= 4  # the serving thread and the main thread, the physics and the log pump
    assert not any(" fifo/" in t for t in out["load0_normal"]["emulator_threads"])  # --priority normal
