"""The sweep without Ray: its grid, job keys, result records and table, and its arguments."""

import csv
import json
import subprocess
import sys

import pytest

from rotorgym.cli import main
from rotorgym.mpc.tracker import TrackerConfig
from rotorgym.runs.mmsa import MMSAConfig
from rotorgym.runs.sweep import DistributedExtraMissing, Job, SweepGrid, run_sweep
from rotorgym.runs.sweep.jobs import execute, mmsa_config, preparation_jobs
from rotorgym.runs.sweep.store import COLUMNS, SweepStore


def test_the_grid_is_the_product_of_its_axes_and_keys_name_each_job():
    axes = {"kinds": ("adaptive", "eval-trim"), "maneuvers": ("obstacle_avoidance", "bob_up"), "seeds": (0, 1, 2),
            "mass_variations": (0.0, 0.03), "cg_variations_m": (0.0, 0.1),
            "reference_models": ("paper", "plant_matched"), "plant": "reduced", "passes": 2}
    grid = SweepGrid(**axes)
    jobs = grid.jobs()
    # adaptive: 2 maneuvers x 2 models x 4 variations x 3 seeds; eval-trim flies no MPC: no model axis
    assert len(jobs) == 2 * 2 * 4 * 3 + 2 * 4 * 3
    assert {j.reference_model for j in jobs if j.kind == "eval-trim"} == {None}
    assert {j.passes for j in jobs if j.kind == "eval-trim"} == {1}
    assert {j.passes for j in jobs if j.kind == "adaptive"} == {2}
    keys = [j.key() for j in jobs]
    assert len(set(keys)) == len(keys) and all("/" not in k for k in keys)
    assert [j.key() for j in SweepGrid(**axes).jobs()] == keys  # the same parameters give the same keys
    assert grid.to_dict()["seeds"] == [0, 1, 2]
    assert Job.from_params(jobs[5].params()) == jobs[5]
    assert keys[0].startswith("adaptive_obstacle_avoidance_s0_m0_cg0_paper_")
    # the warm-up builds each plan, plant and MPC once: seeds and variations share them
    assert len(preparation_jobs(jobs)) == 2 * 2 + 2


def test_tracking_jobs_are_mmsa_runs_and_the_variation_keeps_old_run_keys():
    job = Job("reference-only", "bob_up", 3, 0.03, 0.1, "plant_matched", "synthetic", 2)
    config = mmsa_config(job)
    assert (config.adaptive, config.replan, config.seed, config.passes) == (False, False, 3, 2)
    assert (config.mass_variation, config.cg_variation_m, config.airframe) == (0.03, 0.1, "wake")
    assert mmsa_config(Job("mmsa", "bob_up", 0, 0.0, 0.0, "paper", "synthetic", 4)).replan
    # the vehicle variation entered MMSAConfig later: at zero it stays out of the key (old run
    # folders still resume), otherwise it is part of it
    assert MMSAConfig(mass_variation=0.0).key() == MMSAConfig().key() != MMSAConfig(mass_variation=0.03).key()
    with pytest.raises(ValueError, match="cg_variation_m"):
        MMSAConfig(cg_variation_m=-0.1)
    # the tracker's threads change no number: not in the key; a sweep job takes one thread per CPU
    one = MMSAConfig(tracker=TrackerConfig(real_time_iteration=True, threads=1))
    two = MMSAConfig(tracker=TrackerConfig(real_time_iteration=True, threads=2))
    assert one.key() == two.key() and config.tracker.threads == 1


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"kinds": ()}, "kinds must be a non-empty tuple"),
    ({"kinds": ("adaptive", "adaptive")}, "kinds: 'adaptive' is given twice"),
    ({"kinds": ("fly",)}, "kinds: 'fly' is not one of"),
    ({"maneuvers": ("loop",)}, "maneuvers: 'loop' is not one of"),
    ({"seeds": (-1,)}, "seeds: -1 is not an integer"),
    ({"seeds": (1.5,)}, "seeds: 1.5 is not an integer"),
    ({"mass_variations": (0.3,)}, r"mass_variations: 0.3 is not a number within \[0, 0.2\]"),
    ({"cg_variations_m": (float("nan"),)}, "cg_variations_m: nan is not a number"),
    ({"reference_models": ("exact",)}, "reference_models: 'exact' is not one of"),
    ({"plant": "wind_tunnel"}, "plant must be one of"),
    ({"passes": 0}, r"passes must be an integer within \[1, 200\]"),
])
def test_the_grid_rejects_bad_axes_naming_them(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SweepGrid(**kwargs)


def test_a_failing_job_is_a_record_with_its_error(tmp_path):
    job = Job("eval-trim", "obstacle_avoidance", 0, 0.0, 0.0, None, "reduced", 1)

    def broken(j):
        raise RuntimeError(f"no plan for {j.maneuver}")

    record = execute(job.params(), broken)
    assert record["status"] == "failed" and record["error"] == "RuntimeError: no plan for obstacle_avoidance"
    assert "broken" in record["traceback"] and record["wall_s"] >= 0
    store = SweepStore(tmp_path)
    store.save(record)
    assert store.load(job)["status"] == "failed" and not store.done(job)  # a failed job runs again on resume
    store.save(execute(job.params(), lambda j: {"summary": {"airspeed_rms_m_s": 1.5}}))
    assert store.done(job)
    # a record that is damaged, or names other parameters, is no record
    other = Job("eval-trim", "obstacle_avoidance", 1, 0.0, 0.0, None, "reduced", 1)
    store.path(other).write_text(json.dumps({"job": job.params(), "status": "done"}))
    assert store.load(other) is None
    store.path(other).write_text("{not json")
    assert store.load(other) is None


def test_the_table_has_a_row_per_job_of_the_grid(tmp_path):
    grid = SweepGrid(kinds=("eval-trim",), seeds=(0, 1), plant="reduced")
    store = SweepStore(tmp_path)
    done, missing = grid.jobs()
    store.save(execute(done.params(), lambda j: {"summary": {"airspeed_rms_m_s": 1.5, "succeeded": True}}))
    table = store.gather(grid)
    assert (table["jobs"], table["done"], table["missing"], table["failed"]) == (2, 1, 1, 0)
    assert [r["status"] for r in table["rows"]] == ["done", "missing"]
    assert json.loads((tmp_path / "sweep.json").read_text())["rows"][0]["airspeed_rms_m_s"] == 1.5
    with open(tmp_path / "sweep.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == list(COLUMNS) and rows[0]["airspeed_rms_m_s"] == "1.5" and rows[1]["status"] == "missing"


@pytest.mark.parametrize(("argv", "message"), [
    (["--seeds", "1,1"], "--seeds: 1 is given twice"),
    (["--mass-variations", "0.5"], "--mass-variations: 0.5 is not a number within"),
    (["--workers", "2", "--address", "auto"], "--workers sets the CPUs of the local Ray instance"),
    (["--maneuvers", "all,bob_up"], "--maneuvers: 'all' is not one of"),
])
def test_sweep_command_rejects_bad_arguments(argv, message, tmp_path, capsys):
    assert main(["sweep", "--out", str(tmp_path / "s"), *argv]) == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["--kinds", "fly"], ["--seeds", "x"], ["--seeds", "0,,1"], ["--passes", "0"],
                                  ["--reference-models", "exact"]])
def test_sweep_command_rejects_bad_values_at_parsing(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["sweep", *argv])
    assert exc.value.code == 2 and f"argument {argv[0]}" in capsys.readouterr().err


def test_without_ray_the_sweep_says_how_to_install_it(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray raises ImportError
    with pytest.raises(DistributedExtraMissing, match=r"pip install 'rotorgym\[distributed\]'"):
        run_sweep(SweepGrid(plant="reduced"), tmp_path / "s")
    assert main(["sweep", "--plant", "reduced", "--out", str(tmp_path / "s")]) == 2
    assert "rotorgym[distributed]" in capsys.readouterr().err


def test_importing_the_command_and_the_sweep_does_not_import_ray():
    code = "import sys, rotorgym.cli, rotorgym.runs.sweep; rotorgym.cli.build_parser(); print('ray' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.strip() == "False", done.stderr


class _FakeRay:
    """What connect() asks of Ray, recorded."""

    def __init__(self, initialized=False):
        self.initialized, self.calls = initialized, []

    def is_initialized(self):
        return self.initialized

    def init(self, **kwargs):
        self.calls.append(kwargs)


def test_connect_starts_its_own_local_instance_or_joins_the_cluster(monkeypatch):
    from rotorgym.runs.sweep.execute import connect

    monkeypatch.setenv("ROTORGYM_CACHE_DIR", "/shared/cache")
    local = _FakeRay()
    assert connect(local, 3, None)
    # "local": never the cluster that `ray start` may run on this machine (which refuses num_cpus)
    assert local.calls[0]["address"] == "local" and local.calls[0]["num_cpus"] == 3
    assert local.calls[0]["runtime_env"]["env_vars"]["ROTORGYM_CACHE_DIR"] == "/shared/cache"
    cluster = _FakeRay()
    assert connect(cluster, None, "10.0.0.1:6379")
    assert cluster.calls[0]["address"] == "10.0.0.1:6379" and "num_cpus" not in cluster.calls[0]
    running = _FakeRay(initialized=True)
    assert not connect(running, 2, None) and running.calls == []  # used as it is, and not shut down
    with pytest.raises(ValueError, match="workers"):
        run_sweep(SweepGrid(plant="reduced"), "unused", workers=2, address="auto")
    with pytest.raises(ValueError, match="address must be a non-empty string"):
        run_sweep(SweepGrid(plant="reduced"), "unused", address=" ")
