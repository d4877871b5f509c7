"""Evaluation sweep, summary, confidence intervals, figures, timing and ablation (tiny data)."""

from __future__ import annotations

import json
import math
import zlib
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from igprm import DatasetError, ModelError, ParameterError
from igprm.cli import main
from igprm.dataset import build_dataset, data_hash, load_dataset
from igprm.embed import Embedder, register_embedder
from igprm.experiments import evaluate, mean_ci, read_csv
from igprm.experiments.rows import CACHE_FILE

FAST = dict(nodes=(50, 150), seeds=2, progress=False)


class FakeEmbedder(Embedder):
    """Deterministic stand-in for the sentence model: a unit vector seeded by the text.
    Registered by name, so checkpoints trained with it load from a path like real ones."""

    name, dim = "fake-eval", 12

    def _embed(self, texts):
        rows = [np.random.default_rng(zlib.crc32(t.encode())).normal(size=self.dim) for t in texts]
        return np.asarray(rows, dtype=np.float32).reshape(len(texts), self.dim)


register_embedder(FakeEmbedder.name, FakeEmbedder, replace=True)


@pytest.fixture(scope="module")
def synth(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("data") / "synthetic"
    build_dataset("synthetic", out, seed=0, counts={"train": 4, "val": 2, "test": 4}, progress=False)
    return out


@pytest.fixture(scope="module")
def indoor(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("data") / "indoor"
    build_dataset("indoor", out, seed=0, counts={"train": 4, "val": 2, "test": 4}, progress=False)
    return out


@pytest.fixture(scope="module")
def model_path(synth, tmp_path_factory) -> Path:
    """A tiny cost model trained for one epoch on the 4 training instances (a poor one)."""
    from igprm.model import train

    res = train(load_dataset(synth, "train"), load_dataset(synth, "val"), out_dir=tmp_path_factory.mktemp("model"),
                backbone="unet16", backbone_kwargs={"base": 4}, embed_dim=6, epochs=1, batch_size=4, seed=0,
                embedder=FakeEmbedder(), progress=False, device="cpu")
    return res.best_path


@pytest.fixture(scope="module")
def model(model_path):
    from igprm.model import CostModel

    return CostModel.load(model_path)


def _strip(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k != "timing"}


def _no_timing(rows: list[dict]) -> list[dict]:
    timing = {"predict_ms", "build_ms", "query_ms", "plan_ms"}
    return [{k: v for k, v in r.items() if k not in timing} for r in rows]


# ----------------------------------------------------------------------------- sweep
def test_same_summary_twice_and_rerun_skips(synth, model, tmp_path):
    a = evaluate(synth, tmp_path / "a", model=model, **FAST)
    b = evaluate(synth, tmp_path / "b", model=model, **FAST)
    assert _strip(a) == _strip(b)
    assert a["timing"]["queries_run"] == 4 * (3 * 2 * 2 + 1)  # 3 roadmap methods x 2 nodes x 2 seeds + A*
    again = evaluate(synth, tmp_path / "a", model=model, **FAST)
    assert again["timing"]["queries_run"] == 0 and again["timing"]["instances_run"] == 0
    assert _strip(again) == _strip(a)
    ra, rb = (read_csv(tmp_path / d / "rows.csv") for d in "ab")
    assert _no_timing(ra) == _no_timing(rb)


def test_summary_keys(synth, model, tmp_path):
    s = evaluate(synth, tmp_path, model=model, **FAST)
    assert set(s["results"]) == {"igprm", "prm", "oracle", "astar"}
    assert set(s["results"]["igprm"]) == {"50", "150"} and set(s["results"]["astar"]) == {"grid"}
    entry = s["results"]["prm"]["150"]["all"]
    for metric in ("success", "spl", "dtw", "ndtw"):
        assert metric in entry and f"{metric}_ci" in entry
    assert entry["n"] == 4 and entry["runs"] == 8
    assert set(s["results"]["prm"]["150"]) == {"seen", "unseen", "all"}
    assert s["results"]["prm"]["150"]["seen"]["n"] + s["results"]["prm"]["150"]["unseen"]["n"] == 4
    assert s["model"]["fingerprint"] and s["data"]["data_hash"] and s["versions"]["numpy"]
    assert s["timing"]["predict_ms"]["n"] == 4
    assert s["timing"]["plan_ms"]["prm"]["150"]["n"] == 8


def test_oracle_success_at_least_igprm(synth, model, tmp_path):
    s = evaluate(synth, tmp_path, model=model, methods=("igprm", "oracle"), **FAST)
    for nodes in ("50", "150"):
        assert s["results"]["oracle"][nodes]["all"]["success"] >= s["results"]["igprm"][nodes]["all"]["success"]
    assert s["results"]["oracle"]["150"]["all"]["success"] > 0


def _recompute(rows: list[dict]) -> dict:
    """The documented aggregation, written independently: seed means, then instance means."""
    per = defaultdict(lambda: defaultdict(list))
    for r in rows:
        per[(r["method"], str(r["nodes"]))][r["instance"]].append(r)
    out = {}
    for group, insts in per.items():
        for metric in ("success", "spl", "ndtw", "dtw"):
            means = []
            for items in insts.values():
                vals = [float(r[metric]) for r in items if r[metric] is not None]
                if vals:
                    means.append(math.fsum(vals) / len(vals))
            out[(*group, metric)] = math.fsum(means) / len(means) if means else None
    return out


def test_rows_aggregate_exactly_to_summary(indoor, tmp_path):
    s = evaluate(indoor, tmp_path, methods=("prm", "oracle"), **FAST)
    rows = read_csv(tmp_path / "rows.csv")
    assert len(rows) == 4 * 2 * 2 * 2
    recomputed = _recompute(rows)
    for (method, nodes, metric), value in recomputed.items():
        assert s["results"][method][nodes]["all"][metric] == value
    # the building sets partition the instances
    r = s["results"]["prm"]["50"]
    assert r["seen_building"]["n"] + r["unseen_building"]["n"] == r["all"]["n"] == 4
    assert r["unseen_building"]["n"] == 1


def test_parallel_jobs_give_same_rows(indoor, tmp_path):
    a = evaluate(indoor, tmp_path / "a", methods=("prm",), **FAST)
    b = evaluate(indoor, tmp_path / "b", methods=("prm",), jobs=2, **FAST)
    assert _strip(a) == _strip(b)


def test_dask_local_cluster_gives_same_summary(indoor, tmp_path):
    distributed = pytest.importorskip("distributed")
    a = evaluate(indoor, tmp_path / "a", methods=("prm", "oracle"), **FAST)
    with distributed.LocalCluster(processes=False, n_workers=1, threads_per_worker=2, dashboard_address=None) as cl:
        b = evaluate(indoor, tmp_path / "b", methods=("prm", "oracle"), scheduler=cl.scheduler_address, **FAST)
    assert b["timing"]["scheduler"] == cl.scheduler_address
    assert _strip(a)["results"] == _strip(b)["results"]
    assert (tmp_path / "a" / "rows.csv").read_text().count("\n") == (tmp_path / "b" / "rows.csv").read_text().count("\n")


def test_interrupted_cache_line_is_ignored(indoor, tmp_path):
    full = evaluate(indoor, tmp_path, methods=("prm",), **FAST)
    cache = tmp_path / CACHE_FILE
    lines = cache.read_text().splitlines(keepends=True)
    cache.write_text("".join(lines[:-3]) + lines[-3][: len(lines[-3]) // 2])  # cut mid-line
    again = evaluate(indoor, tmp_path, methods=("prm",), **FAST)
    assert again["timing"]["queries_run"] == 3
    assert _strip(again) == _strip(full)
    final = evaluate(indoor, tmp_path, methods=("prm",), **FAST)
    assert final["timing"]["queries_run"] == 0


def test_other_model_reruns_only_model_methods(synth, model, tmp_path):
    from igprm.model import CostModel, train

    evaluate(synth, tmp_path, model=model, methods=("igprm", "prm"), **FAST)
    res = train(load_dataset(synth, "train"), load_dataset(synth, "val"), out_dir=tmp_path / "m2",
                backbone="unet16", backbone_kwargs={"base": 4}, embed_dim=6, epochs=1, batch_size=4, seed=1,
                embedder=FakeEmbedder(), progress=False, device="cpu")
    other = CostModel.load(res.best_path, embedder=FakeEmbedder())
    s = evaluate(synth, tmp_path, model=other, methods=("igprm", "prm"), **FAST)
    assert s["timing"]["queries_run"] == 4 * 2 * 2  # igprm only; prm rows reused


def test_model_of_other_env_is_refused(indoor, model, tmp_path):
    with pytest.raises(ModelError, match="synthetic"):
        evaluate(indoor, tmp_path, model=model, methods=("igprm",), **FAST)


def test_bad_parameters(synth, tmp_path):
    with pytest.raises(ParameterError, match="unknown method"):
        evaluate(synth, tmp_path, methods=("dijkstra",), **FAST)
    with pytest.raises(ParameterError, match="nodes"):
        evaluate(synth, tmp_path, methods=("prm",), nodes=(1,), progress=False)
    with pytest.raises(ParameterError, match="seeds"):
        evaluate(synth, tmp_path, methods=("prm",), seeds=0, progress=False)
    with pytest.raises(ModelError, match="no model"):
        evaluate(synth, tmp_path, model=str(tmp_path / "missing.pt"), methods=("igprm",), **FAST)


def test_data_hash_follows_the_split_files_only(synth):
    import copy

    manifest = load_dataset(synth, "test").manifest
    base = data_hash(manifest)
    relabelled = copy.deepcopy(manifest)
    relabelled["created_by"] = "another run"  # bookkeeping outside the files: same data
    assert data_hash(relabelled) == base
    edited = copy.deepcopy(manifest)
    split = sorted(edited["files"])[0]
    entry = edited["files"][split]
    if isinstance(entry, dict):
        entry["sha256"] = "0" * 64
    else:
        edited["files"][split] = "0" * 64
    assert data_hash(edited) != base


# ------------------------------------------------------------------- instructions
def _intent_file(tmp_path: Path, intents: list[str]) -> Path:
    path = tmp_path / "mine.json"
    path.write_text(json.dumps({i: [f"my own words for {i}", f"another way to say {i}"] for i in intents}))
    return path


def test_instructions_file_relabels_by_intent(synth, tmp_path):
    path = _intent_file(tmp_path, ["narrow", "wide", "shortest"])
    s = evaluate(synth, tmp_path / "out", methods=("prm",), instructions=path, **FAST)
    assert s["instruction_sets"] == ["custom", "all"]
    assert s["results"]["prm"]["50"]["custom"]["n"] == 4
    rows = read_csv(tmp_path / "out" / "rows.csv")
    data = load_dataset(synth, "test")
    for r in rows:
        assert r["instruction_set"] == "custom"
        assert r["intent"] == data.intent[r["index"]]
        assert r["instruction"] in (f"my own words for {r['intent']}", f"another way to say {r['intent']}")
    # seeded: the same draw again
    s2 = evaluate(synth, tmp_path / "out2", methods=("prm",), instructions=path, **FAST)
    assert _no_timing(read_csv(tmp_path / "out2" / "rows.csv")) == _no_timing(rows) and _strip(s2)["results"] == s["results"]


def test_instructions_file_missing_intent_is_an_error(synth, tmp_path):
    needed = set(load_dataset(synth, "test").intent)
    drop = sorted(needed)[0]
    path = _intent_file(tmp_path, [i for i in ("narrow", "wide", "shortest") if i != drop])
    with pytest.raises(DatasetError, match=f"no sentence for intent.*{drop}"):
        evaluate(synth, tmp_path / "out", methods=("prm",), instructions=path, **FAST)


def test_instructions_file_unknown_intent_is_an_error(synth, tmp_path):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"sideways": ["crab walk"]}))
    with pytest.raises(DatasetError, match="sideways"):
        evaluate(synth, tmp_path / "out", methods=("prm",), instructions=path, **FAST)


# ------------------------------------------------------------------------------ CLI
def test_cli_evaluate_and_figures(synth, tmp_path, capsys):
    path = _intent_file(tmp_path, ["narrow", "wide", "shortest"])
    out = tmp_path / "cli"
    rc = main(["evaluate", "--env", "synthetic", "--data", str(synth), "--methods", "prm,oracle", "--nodes", "50",
               "--seeds", "1", "--instructions", str(path), "--no-progress", "--out", str(out)])
    assert rc == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["results"]["oracle"]["50"]["custom"]["n"] == 4
    assert (out / "nodes.png").stat().st_size > 0
    assert "oracle" in capsys.readouterr().out
    rc = main(["evaluate", "figures", str(out), "--sets", "custom", "--out", str(tmp_path / "f.png")])
    assert rc == 0 and (tmp_path / "f.png").stat().st_size > 0


def test_cli_model_path_and_bench_e2e(synth, model_path, tmp_path, capsys):
    out = tmp_path / "cli"
    rc = main(["evaluate", "--env", "synthetic", "--data", str(synth), "--model", str(model_path), "--methods",
               "igprm,astar", "--nodes", "50", "--seeds", "1", "--no-progress", "--no-figure", "--out", str(out)])
    assert rc == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["model"]["path"] == str(model_path.resolve()) and len(summary["model"]["sha256"]) == 64
    assert summary["results"]["astar"]["grid"]["all"]["n"] == 4
    capsys.readouterr()
    rc = main(["bench", "e2e", "--data", str(synth), "--model", str(model_path), "--n", "3", "--nodes", "50",
               "--threads", "1", "--json"])
    assert rc == 0
    last = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    for key in ("predict_ms", "plan_ms", "e2e_ms", "predict_ms_mean", "plan_ms_mean", "e2e_ms_mean"):
        assert last[key] > 0
    assert last["n"] == 3 and last["nodes"] == 50 and last["e2e_ms"] >= last["plan_ms"]


def test_cli_errors(synth, tmp_path, capsys):
    assert main(["evaluate", "--env", "indoor", "--data", str(synth), "--methods", "prm", "--out", str(tmp_path)]) == 1
    assert "not 'indoor'" in capsys.readouterr().err
    assert main(["evaluate", "--env", "synthetic", "--data", str(synth)]) == 1
    assert "--out" in capsys.readouterr().err


# ------------------------------------------------------------------------------- CI
@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(0, 1, allow_nan=False), min_size=2, max_size=40), st.sampled_from(["bootstrap", "normal"]))
def test_ci_brackets(values, method):
    lo, hi = mean_ci(values, method=method, bounds=(0.0, 1.0))
    assert lo <= hi
    assert 0.0 <= lo and hi <= 1.0
    if method == "bootstrap":
        assert min(values) <= lo and hi <= max(values)
    assert mean_ci(values, method=method, bounds=(0.0, 1.0)) == (lo, hi)  # deterministic


def test_ci_edge_cases_and_agreement():
    assert mean_ci([0.7]) is None and mean_ci([]) is None
    assert mean_ci([1.0, 1.0, 1.0]) == (1.0, 1.0)
    assert mean_ci([1.0, float("nan"), 1.0]) == (1.0, 1.0)
    rng = np.random.default_rng(0)
    x = (rng.random(400) < 0.5).astype(float)
    boot, normal = mean_ci(x), mean_ci(x, method="normal")
    assert abs(boot[0] - normal[0]) < 0.015 and abs(boot[1] - normal[1]) < 0.015
    assert boot[0] < x.mean() < boot[1] and 0.08 < boot[1] - boot[0] < 0.12  # ~ 2 * 1.96 * 0.5 / 20
    with pytest.raises(ParameterError):
        mean_ci(x, method="jackknife")
    with pytest.raises(ParameterError):
        mean_ci(x, level=1.5)


# ----------------------------------------------------------------- figures, timing
def test_qualitative_and_nodes_figures(synth, model, tmp_path):
    from igprm.experiments.figures import nodes_figure, pick_instances, qualitative_figure

    split = load_dataset(synth, "test")
    picked = pick_instances(split)
    assert sorted(split.intent[i] for i in picked) == sorted(set(split.intent))
    out = qualitative_figure(split, model, tmp_path / "q.png", nodes=50)
    assert out.stat().st_size > 0
    s = evaluate(synth, tmp_path / "e", model=model, methods=("igprm", "prm"), **FAST)
    assert nodes_figure(s, tmp_path / "n.png").stat().st_size > 0
    with pytest.raises(ParameterError):
        nodes_figure(s, tmp_path / "x.png", methods=("oracle",))


def test_time_pipeline(synth, model):
    from igprm.experiments.timing import time_pipeline

    res = time_pipeline(load_dataset(synth, "test"), model, n=3, nodes=50, warmup=1, progress=False)
    assert res["n"] == 3 and len(res["per_instance"]["e2e_ms"]) == 3
    for i in range(3):
        per = {k: v[i] for k, v in res["per_instance"].items()}
        assert per["predict_ms"] == pytest.approx(per["embed_ms"] + per["net_ms"])
        assert per["e2e_ms"] >= per["predict_ms"] + per["plan_ms"] - 1e-6
    assert res["e2e_ms"]["median"] > 0


# ----------------------------------------------------------------------- ablation
def test_ablation_runs_and_resumes(synth, tmp_path):
    from igprm.experiments.ablation import run_ablation, variants
    from igprm.experiments.figures import ablation_figure

    assert [v.folder for v in variants((8, 16))] == ["d8", "d16", "d384-identity"]
    kw = dict(data=synth, dims=(4,), identity=True, backbone="unet16", backbone_kwargs={"base": 4}, epochs=1,
              batch_size=4, nodes=50, seeds=1, device="cpu", embedder=FakeEmbedder(), progress=False)
    doc = run_ablation(tmp_path, **kw)
    first, raw = doc["variants"]
    assert first["status"] == "done" and first["embed_dim"] == 4
    assert set(first["results"]) == {"seen", "unseen", "all"} and first["results"]["all"]["n"] == 4
    assert raw["embed_dim"] == FakeEmbedder.dim and raw["projection"] == "identity"
    assert raw["status"] == "done" or (raw["status"] == "skipped" and "projection" in raw["reason"])
    assert json.loads((tmp_path / "ablation.json").read_text()) == doc
    again = run_ablation(tmp_path, **kw)
    assert again["variants"][0]["results"] == first["results"]
    assert json.loads((tmp_path / "d4" / "eval" / "summary.json").read_text())["timing"]["queries_run"] == 0
    assert ablation_figure(again, tmp_path / "a.png").stat().st_size > 0
