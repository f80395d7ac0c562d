"""The Ray examples (docs/CLUSTER.md §4) against a local Ray cluster started here and shut down after:
a sharded sweep equals the unsharded one byte for byte (JSON), the driver's merge refuses incomplete
shard sets, and the adaptive search samples the failure region more densely. Skipped when Ray is not
installed (`pip install ray`)."""
import json
import sys

import pytest

ray = pytest.importorskip("ray")

import hrc  # noqa: E402
from conftest import EXAMPLES  # noqa: E402

sys.path.insert(0, str(EXAMPLES))
import ray_adaptive  # noqa: E402
import ray_sweep  # noqa: E402


@pytest.fixture(scope="module")
def local_ray():
    ray_sweep.init_local_ray()
    assert ray.is_initialized()
    assert ray.cluster_resources().get("CPU") == 2
    yield
    ray.shutdown()
    assert not ray.is_initialized()


def test_ray_shards_merge_to_the_unsharded_sweep(local_ray):
    text = ray_sweep.SCENARIO.read_text()
    rows, _ = ray_sweep.sharded_sweep(text, 40, 3, 4)
    whole = hrc.sweep(hrc.Scenario.from_toml(text, "whole.toml"), 40, 3)
    assert len(rows) == 40
    assert json.dumps(rows) == json.dumps(whole)
    shards = ray.get([ray_sweep.sweep_shard.remote(text, 40, 3, i, 4) for i in range(4)])
    with pytest.raises(ValueError, match="missing shards \\[1\\]"):
        ray_sweep.merge([shards[0], shards[2], shards[3]], 40, 4)
    with pytest.raises(ValueError, match="duplicate shard 2/4"):
        ray_sweep.merge(shards + [shards[2]], 40, 4)
    assert ray_sweep.merge(list(reversed(shards)), 40, 4) == whole


def test_adaptive_search_refines_around_the_failures(local_ray):
    r = ray_adaptive.refine(ray_sweep.SCENARIO.read_text(), 64, 5, 4)
    assert r["box"] is not None, "stage 1 found no failure to refine around"
    narrowed = 0
    for key in ray_adaptive.REFINED:
        lo, hi = r["box"][key]
        flo, fhi = r["full"][key]
        assert flo <= lo < hi <= fhi, (key, r["box"], r["full"])
        narrowed += (hi - lo) < 0.9 * (fhi - flo)
        # Every stage-2 run lies in the box.
        assert all(lo <= row[key] <= hi for row in r["fine"]), key
    assert narrowed >= 1, r["box"]
    coarse, fine = ray_adaptive.rate(r["coarse"]), ray_adaptive.rate(r["fine"])
    print(f"failure rate: full ranges {coarse:.3f}, failure box {fine:.3f}, box {r['box']}")
    assert fine > coarse, (coarse, fine, r["box"])
    # docs/CLUSTER.md §4: 1 failure in 64 over the full ranges, 21 in 64 in the box (seeds 5 and 6).
    assert coarse <= 3 / 64 and abs(fine - 21 / 64) <= 6 / 64, (coarse, fine)
