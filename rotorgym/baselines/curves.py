"""Learning curves of a training run: ``learning_curve.png`` from SB3's ``logs/progress.csv``.

The curve is the mean return and length of the last 100 training episodes (SB3's
``rollout/ep_rew_mean`` and ``rollout/ep_len_mean``: the training env's rewards before the
reward normalization, so with ``capped_reward`` the capped ones) against env steps, with a
dashed line where ``train_stats.json`` says a stage ends (pre-training on the reduced plants,
then the target plant). Episode length
says how long the policy stays within the termination limits, which the return mixes with
the tracking cost.

:func:`write_tensorboard_events` writes the same log as TensorBoard scalars for a run that was
trained without TensorBoard installed (``python -m rotorgym.baselines.curves RUN_DIR``): every
numeric column of ``progress.csv`` at its row's ``time/total_timesteps``, SB3's own tags. A run
trained with TensorBoard installed has SB3's event files already.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

from rotorgym.io import atomic_write


def read_progress(run_dir: str | Path) -> dict[str, list[float]]:
    """Columns of ``run_dir/logs/progress.csv`` as floats (NaN where a row has no value)."""
    path = Path(run_dir) / "logs" / "progress.csv"
    columns: dict[str, list[float]] = {}
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    for row in rows:
        for k, v in row.items():
            try:
                value = float(v) if v not in (None, "") else math.nan
            except ValueError:
                value = math.nan
            columns.setdefault(k, []).append(value)
    return columns


def plot_learning_curve(run_dir: str | Path) -> Path | None:
    """Write ``run_dir/learning_curve.png``; returns its path, or None without matplotlib or
    without logged episodes."""
    run_dir = Path(run_dir)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    cols = read_progress(run_dir)
    steps, ret, length = (cols.get(k, []) for k in ("time/total_timesteps", "rollout/ep_rew_mean",
                                                     "rollout/ep_len_mean"))
    points = [(s, r, n) for s, r, n in zip(steps, ret, length) if not (math.isnan(s) or math.isnan(r))]
    if not points:
        return None
    ends: list[tuple[str, float]] = []
    stats = run_dir / "train_stats.json"
    if stats.is_file():
        total = 0.0
        for stage in json.loads(stats.read_text()).get("stages", []):
            total += stage["env_steps"]
            ends.append((f"{stage['stage']} ({stage['plant']})", total))
    fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    xs = [p[0] for p in points]
    axes[0].plot(xs, [p[1] for p in points], lw=1.2)
    axes[1].plot(xs, [p[2] for p in points], lw=1.2)
    for label, end in ends[:-1]:
        for ax in axes:
            ax.axvline(end, color="0.5", ls="--", lw=0.8)
        axes[0].annotate(f"end of {label}", (end, 0.02), xycoords=("data", "axes fraction"), fontsize=7,
                         rotation=90, ha="right", va="bottom")
    axes[0].set(ylabel="training return (mean of 100)", title=run_dir.name)
    axes[1].set(xlabel="env steps", ylabel="episode length (windows)")
    for ax in axes:
        ax.grid(alpha=0.3)
    path = run_dir / "learning_curve.png"
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=90, bbox_inches="tight"))
    plt.close(fig)
    return path


def write_tensorboard_events(run_dir: str | Path) -> Path:
    """TensorBoard event file of ``run_dir/logs/progress.csv`` in ``run_dir/logs`` (module
    docstring); returns its path.

    Raises
    ------
    ImportError : TensorBoard is not installed (the ``rl`` extra has it).
    FileExistsError : ``run_dir/logs`` has event files already (SB3's, or an earlier conversion).
    """
    from torch.utils.tensorboard import SummaryWriter

    logs = Path(run_dir) / "logs"
    existing = sorted(logs.glob("events.out.tfevents.*"))
    if existing:
        raise FileExistsError(f"{logs} has TensorBoard event files already: {existing[0].name}")
    cols = read_progress(run_dir)
    steps = cols.get("time/total_timesteps", [])
    writer = SummaryWriter(log_dir=str(logs), filename_suffix=".from_progress_csv")
    try:
        for tag, values in cols.items():
            if tag == "time/total_timesteps":
                continue
            for step, value in zip(steps, values):
                if not (math.isnan(step) or math.isnan(value)):
                    writer.add_scalar(tag, value, int(step))
    finally:
        writer.close()
    return sorted(logs.glob("events.out.tfevents.*"))[-1]


if __name__ == "__main__":  # pragma: no cover - a command-line convenience
    import sys

    for folder in sys.argv[1:]:
        print(write_tensorboard_events(folder))
