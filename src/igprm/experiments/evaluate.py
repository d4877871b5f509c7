"""The paper's evaluation sweep: every method on every test instance, rows and summary.

``evaluate(data, out, ...)`` runs the methods of :mod:`igprm.experiments.methods` at each
node count with K roadmap seeds on each instance of a dataset split and writes into ``out``:

* ``rows.jsonl``: the resumable row cache (:mod:`igprm.experiments.rows`);
* ``rows.csv``: the rows of this evaluation, one per (instance, method, nodes, seed);
* ``summary.json``: ``results`` (:mod:`igprm.experiments.summary`), ``timing``, the model,
  the data, the machine and versions, and how the intervals were computed.

Cost prediction runs once per instance in the main process (``predict_batch``) and is shared
by ``igprm`` and ``astar`` at every node count and seed. Planning runs per instance, in
parallel with joblib (``jobs``) or on a Dask cluster (``scheduler``, joblib's dask backend);
results depend only on the inputs, so every way of running gives the same rows. Roadmap seed
of instance i, seed index j: ``child_seed(seed, i, j)``, shared by all methods and node
counts (common random numbers).
"""

from __future__ import annotations

import json
import logging
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator, Mapping, Sequence

import numpy as np

from igprm.dataset import DatasetSplit, data_hash, load_dataset
from igprm.envs import INTENTS, check_env, env_spec
from igprm.envs.base import child_seed
from igprm.errors import DatasetError, ParameterError
from igprm.experiments import rows as rowio
from igprm.experiments import summary as summ
from igprm.experiments.ci import CI_METHODS
from igprm.experiments.inputs import custom_instructions, instance_grid, load_model
from igprm.experiments.methods import USES_MODEL, Problem, Task, check_methods, planner_settings, run_problem, sweep_keys

logger = logging.getLogger(__name__)

DEFAULT_NODES: tuple[int, ...] = (50, 150, 300)
DEFAULT_SEEDS = 3
DEFAULT_METHODS: tuple[str, ...] = ("igprm", "prm", "oracle", "astar")
SUMMARY_FILE = "summary.json"
FORMAT = "igprm-evaluation"
FORMAT_VERSION = 1
#: Instances predicted per model call.
PREDICT_CHUNK = 32


# ---------------------------------------------------------------------------- sweep
@dataclass(frozen=True)
class _Instance:
    key: str
    index: int
    meta: dict[str, Any]
    tasks: tuple[tuple[Task, str], ...]  # (task, fingerprint), still to run


def _check_int(name: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ParameterError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _check_nodes(nodes: Sequence[int]) -> tuple[int, ...]:
    out = tuple(dict.fromkeys(_check_int("nodes", n, 2) for n in nodes))
    if not out:
        raise ParameterError("no node counts given")
    return out


def paper_protocol(model: Any, conditioning: str | None) -> str:
    """The conditioning an evaluation runs with: ``conditioning`` when given, else the
    paper's protocol ("sentence") where the model supports it, else its default."""
    from igprm.costs.conditioning import declared_conditionings

    if conditioning is not None:
        model.conditioning(conditioning)  # refuses one the model does not support
        return conditioning
    supported = declared_conditionings(model.data)
    return "sentence" if "sentence" in supported else next(iter(supported))


def _predict(model: Any, split: DatasetSplit, indices: Sequence[int], texts: Sequence[str],
             progress: bool, conditioning: str | None = None) -> tuple[dict[int, np.ndarray], dict[int, float]]:
    """Predicted cost and amortised milliseconds per instance, in chunks of PREDICT_CHUNK."""
    from tqdm import tqdm

    costs: dict[int, np.ndarray] = {}
    ms: dict[int, float] = {}
    scale = float(getattr(model, "pixel_scale", 1.0))  # instances are at their model's working scale
    with tqdm(total=len(indices), desc="predict costs", unit="inst", disable=not progress, file=sys.stderr) as bar:
        for start in range(0, len(indices), PREDICT_CHUNK):
            chunk = list(indices[start:start + PREDICT_CHUNK])
            t0 = time.perf_counter()
            out = model.predict_batch([instance_grid(split, i, scale) for i in chunk], [texts[i] for i in chunk],
                                      conditioning=conditioning)
            each = (time.perf_counter() - t0) * 1e3 / len(chunk)
            for i, cost in zip(chunk, out):
                costs[i], ms[i] = cost, each
            bar.update(len(chunk))
    return costs, ms


def _results(problems: Sequence[Problem], tasks: Sequence[Sequence[Task]], jobs: int,
             scheduler: str | None) -> Iterator[list[dict[str, Any]]]:
    """Rows of each problem, in order: in process, with joblib workers, or on Dask."""
    if not problems:
        return
    if jobs == 1 and scheduler is None:
        for p, t in zip(problems, tasks):
            yield run_problem(p, t)
        return
    from joblib import Parallel, delayed, parallel_config

    calls = (delayed(run_problem)(p, t) for p, t in zip(problems, tasks))
    if scheduler is None:
        yield from Parallel(n_jobs=jobs, return_as="generator")(calls)
        return
    try:
        from dask.distributed import Client
    except ImportError as exc:
        raise ParameterError("--scheduler needs dask.distributed: pip install 'igprm[dask]'") from exc
    try:
        client = Client(scheduler, timeout=30)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ParameterError(f"cannot reach the Dask scheduler at {scheduler!r}: {exc}") from exc
    try:
        with parallel_config(backend="dask"):
            yield from Parallel(n_jobs=-1, return_as="generator")(calls)
    finally:
        client.close()


def _sentences(ds: DatasetSplit, instructions: str | Path | Mapping[str, Sequence[str]] | None,
               seed: int) -> tuple[list[str], dict[str, Any] | None]:
    """The instruction of every instance, and a description of the custom file (None: the dataset's)."""
    if instructions is None:
        return list(ds.instruction), None
    from igprm.instructions import load_instruction_file

    if isinstance(instructions, Mapping):
        mapping, source = {k: list(v) for k, v in instructions.items()}, "the instructions mapping"
        unknown = [k for k in mapping if k not in INTENTS[ds.env]]
        if unknown:
            raise DatasetError(f"{source}: unknown intent(s) {', '.join(map(repr, unknown))} for {ds.env!r}")
    else:
        mapping, source = load_instruction_file(instructions, ds.env, INTENTS[ds.env]), str(instructions)
    texts = custom_instructions(ds, mapping, seed, source)
    return texts, {"source": source, "intents": {k: len(v) for k, v in mapping.items()}}


def _queries(ds: DatasetSplit, n: int, texts: Sequence[str], custom: bool, methods: Sequence[str],
             keys: Mapping[str, list[int | str]], seeds: int, seed: int, cache: rowio.RowCache,
             base_fp: Mapping[str, Any], model_fp: str | None
             ) -> tuple[list[_Instance], list[tuple[rowio.RowKey, str]]]:
    """Every query of the sweep as (row key, fingerprint), and the instances with queries the
    cache does not hold yet."""
    todo: list[_Instance] = []
    wanted: list[tuple[rowio.RowKey, str]] = []
    for i in range(n):
        key = f"{ds.split}-{i:04d}"
        tags = ds.tags[i]
        meta = {"instance": key, "index": i, "env": ds.env, "intent": ds.intent[i], "instruction": texts[i],
                "instruction_set": "custom" if custom else str(tags.get("instruction_split", "seen")),
                "building": tags.get("building"), "unseen_building": tags.get("unseen_building")}
        missing = []
        for method in methods:
            for nk in keys[method]:
                for j in range(1 if method == "astar" else seeds):
                    task = Task(method, nk, j, child_seed(seed, i, j))
                    parts = {**base_fp, "instance": key, "method": method, "nodes": nk, "seed": task.seed}
                    if method in USES_MODEL:
                        parts.update(model=model_fp, instruction=texts[i])
                    fp = rowio.fingerprint(parts)
                    rk = (key, method, str(nk), j)
                    wanted.append((rk, fp))
                    if cache.get(rk, fp) is None:
                        missing.append((task, fp))
        if missing:
            todo.append(_Instance(key, i, meta, tuple(missing)))
    return todo, wanted


def evaluate(data: str | Path | DatasetSplit, out: str | Path, *, split: str = "test", env: str | None = None,
             model: Any = None, conditioning: str | None = None,
             methods: Sequence[str] = DEFAULT_METHODS, nodes: Sequence[int] = DEFAULT_NODES,
             seeds: int = DEFAULT_SEEDS, instructions: str | Path | Mapping[str, Sequence[str]] | None = None,
             jobs: int = 1, scheduler: str | None = None, seed: int = 0, limit: int | None = None,
             ci_method: str = "bootstrap", progress: bool = True, command: str | None = None) -> dict[str, Any]:
    """Run the sweep and write rows.csv and summary.json into ``out``; return the summary.

    Args:
        data: a dataset folder or a loaded :class:`DatasetSplit`.
        out: output folder (created); its rows.jsonl makes re-runs skip finished queries.
        split: the split to evaluate when ``data`` is a folder.
        env: when given, the environment the data must be of.
        model: a CostModel, a checkpoint path or a bundled name (default: the bundled model
            of the data's environment); only loaded when igprm or astar runs.
        conditioning: what the model is conditioned on ("reading", "sentence"); None: the
            paper's protocol, the sentence, for models that support it (the paper tables),
            else the model's default (the building model: the reading). The summary's
            ``model.conditioning`` records it.
        methods: some of igprm, prm, oracle, astar.
        nodes: roadmap node counts (each >= 2).
        seeds: roadmap seeds K per instance (A* runs once).
        instructions: a JSON file or mapping {intent: [sentences]}: each instance gets one of
            its intent's sentences (drawn with ``seed``); the rows form the set "custom".
        jobs: joblib worker processes (-1 = all cores); ignored with ``scheduler``.
        scheduler: address of a Dask scheduler (tcp://host:port) to run the planning on.
        seed: base seed of roadmaps and custom sentences.
        limit: evaluate only the first ``limit`` instances.
        ci_method: "bootstrap" or "normal" (:mod:`igprm.experiments.ci`).
        progress: tqdm progress bars on stderr.
        command: the command line, recorded in the summary.
    """
    from tqdm import tqdm

    t_start = time.perf_counter()
    methods = check_methods(methods)
    node_list = _check_nodes(nodes)
    seeds = _check_int("seeds", seeds, 1)
    seed = _check_int("seed", seed, 0)
    if isinstance(jobs, bool) or not isinstance(jobs, (int, np.integer)) or jobs == 0 or jobs < -1:
        raise ParameterError(f"jobs must be a positive integer or -1 (all cores), got {jobs!r}")
    if ci_method not in CI_METHODS:
        raise ParameterError(f"unknown confidence interval method {ci_method!r}; expected one of {', '.join(CI_METHODS)}")
    ds = data if isinstance(data, DatasetSplit) else load_dataset(data, split)
    if env is not None and check_env(env) != ds.env:
        raise DatasetError(f"{'the split' if isinstance(data, DatasetSplit) else data} holds {ds.env!r} data, "
                           f"not {env!r}")
    env = check_env(ds.env)
    n_total = len(ds)
    n = n_total if limit is None else min(_check_int("limit", limit, 1), n_total)
    if n == 0:
        raise DatasetError(f"the {ds.split} split has no instances to evaluate")

    texts, custom_info = _sentences(ds, instructions, seed)
    custom = custom_info is not None

    dhash = data_hash(ds.manifest)
    keys = {m: sweep_keys(m, node_list) for m in methods}
    needs_model = any(m in USES_MODEL for m in methods)
    cost_model, model_info = load_model(model, env) if needs_model else (None, None)
    if cost_model is not None:
        conditioning = paper_protocol(cost_model, conditioning)
        model_info["conditioning"] = conditioning
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    cache = rowio.RowCache(folder)
    todo, wanted = _queries(ds, n, texts, custom, methods, keys, seeds, seed, cache,
                            {"data": dhash, "split": ds.split, "planner": planner_settings()},
                            None if model_info is None else f"{model_info['fingerprint']}:{conditioning}")
    logger.info("%d of %d instances have queries to run (%d rows cached)", len(todo), n, len(cache))

    predict_idx = [inst.index for inst in todo if any(t.method in USES_MODEL for t, _ in inst.tasks)]
    costs, predict_ms = _predict(cost_model, ds, predict_idx, texts, progress, conditioning) \
        if predict_idx else ({}, {})
    problems = [Problem(inst.key, ds.occupancy[inst.index], ds.expert_cost[inst.index], ds.start[inst.index],
                        ds.goal[inst.index], ds.gt_path[inst.index], costs.get(inst.index)) for inst in todo]
    task_lists = [[t for t, _ in inst.tasks] for inst in todo]

    with tqdm(total=len(todo), desc=f"evaluate {env}", unit="inst", disable=not progress, file=sys.stderr) as bar:
        for inst, result in zip(todo, _results(problems, task_lists, int(jobs), scheduler)):
            fps = [fp for _, fp in inst.tasks]
            rows = []
            for row, fp in zip(result, fps):
                pm = predict_ms.get(inst.index) if row["method"] in USES_MODEL else None
                rows.append({**inst.meta, **row, "predict_ms": pm, "fingerprint": fp})
            cache.add(rows)
            bar.update(1)

    all_rows = []
    for rk, fp in wanted:
        row = cache.get(rk, fp)
        if row is None:  # pragma: no cover - every wanted row was just computed
            raise DatasetError(f"row {rk} is missing after the sweep")
        all_rows.append(row)
    all_rows = rowio.sort_rows(all_rows, methods)
    rowio.write_csv(folder / rowio.CSV_FILE, all_rows)

    from igprm.experiments.timing import machine_info

    spec = env_spec(env)
    sets = summ.instruction_sets(custom, spec.held_out, readings=spec.reading_keys)
    result = {
        "format": FORMAT, "format_version": FORMAT_VERSION, "env": env, "split": ds.split,
        "methods": list(methods), "nodes": {m: [str(k) for k in keys[m]] for m in methods},
        "seeds": seeds, "seed": seed, "instances": n, "instruction_sets": list(sets),
        "instructions": custom_info,
        "success_threshold": planner_settings()["success_threshold"], "planner": planner_settings(),
        "ci": summ.ci_description(ci_method),
        "results": summ.aggregate(all_rows, methods, keys, sets, ci_method=ci_method),
        "timing": {**summ.timing(all_rows, methods, keys), "wall_s": time.perf_counter() - t_start,
                   "queries_run": sum(len(t) for t in task_lists), "instances_run": len(todo),
                   "jobs": int(jobs), "scheduler": scheduler},
        "model": model_info,
        "data": {"path": None if isinstance(data, DatasetSplit) else str(Path(data).resolve()), "env": env,
                 "split": ds.split, "data_hash": dhash,
                 "split_sha256": (ds.manifest.get("files", {}).get(ds.split) or {}).get("sha256"),
                 "seed": ds.manifest.get("seed"), "corpus": ds.manifest.get("corpus"),
                 "counts": ds.manifest.get("counts"), "instances": n_total,
                 "same_dataset_as_model": None if model_info is None else model_info["train_data_hash"] == dhash},
        "versions": machine_info(),
        "command": command,
    }
    text = json.dumps(result, indent=2, allow_nan=False) + "\n"
    (folder / SUMMARY_FILE).write_text(text, encoding="utf-8")
    logger.info("wrote %s and %s", folder / rowio.CSV_FILE, folder / SUMMARY_FILE)
    return json.loads(text)


def load_summary(path: str | Path) -> dict[str, Any]:
    """Read a summary.json (a file or an evaluation folder); :class:`DatasetError` if it is not one."""
    from igprm.experiments.documents import read_document

    return read_document(path, SUMMARY_FILE, FORMAT, "evaluation summary")
