"""How well AdaptiveKLPPO's β controller holds the KL at its target, read from the benchmark runs' training logs.

    python benchmarks/kl_trace.py --name kl_penalty --out benchmarks/results

Every update's ``train/kl`` (mean exact KL(π_old‖π) over the rollout, measured after the epochs), ``train/kl_coef``
(β used in the update) and ``train/kl_target`` are SB3 logger scalars, kept in each run record
(``benchmarks/records/<name>/``). For every AdaptiveKLPPO run this reports the fraction of updates whose KL stayed within
[kl_target/1.5, 1.5·kl_target] (the band inside which β is left alone), and plots KL and β against timesteps.
Written: ``<out>/<name>_kl.md`` and ``<out>/<name>_kl_<env>.png``.
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import records

TOLERANCE = 1.5


def kl_trace(train: dict[str, list[float | None]]) -> dict[str, np.ndarray]:
    """Per update: ``timesteps``, ``kl``, ``kl_coef`` and ``kl_target`` from a run record's ``train`` scalars."""
    keys = {"timesteps": "time/total_timesteps", "kl": "train/kl", "kl_coef": "train/kl_coef", "kl_target": "train/kl_target"}
    columns = {name: train.get(key) or [] for name, key in keys.items()}
    rows = [i for i in range(len(columns["kl"])) if columns["kl"][i] is not None and columns["kl_coef"][i] is not None]
    return {
        name: np.array([column[i] if i < len(column) and column[i] is not None else np.nan for i in rows])
        for name, column in columns.items()
    }


def in_band(trace: dict[str, np.ndarray]) -> float:
    """Fraction of updates with kl_target/1.5 <= KL <= 1.5·kl_target."""
    kl, target = trace["kl"], trace["kl_target"]
    return float(np.mean((kl >= target / TOLERANCE) & (kl <= target * TOLERANCE)))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--records", type=Path, default=records.RECORDS)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    parser.add_argument("--name", default="kl_penalty")
    args = parser.parse_args(argv)

    traces: dict[str, dict[str, list[tuple[int, dict[str, np.ndarray]]]]] = defaultdict(lambda: defaultdict(list))
    for run in records.load(args.records, args.name)[0]:
        trace = kl_trace(run["train"])
        if len(trace["kl"]):
            traces[run["env"]][run["algo"]].append((run["seed"], trace))
    if not traces:
        print(f"no AdaptiveKLPPO run records in {args.records / args.name}", file=sys.stderr)
        return 2

    lines = [
        f"# AdaptiveKLPPO: measured KL against its target (`{args.name}`)",
        "",
        "Per update, `train/kl` is the mean exact KL(π_old‖π) over the whole rollout after all epochs; β doubles when "
        "it exceeds 1.5·kl_target and halves below kl_target/1.5. *In band*: fraction of updates with KL inside "
        "[kl_target/1.5, 1.5·kl_target] (mean ± std over seeds). *Median KL / target* and the final β are over seeds "
        "too. From the run records by `benchmarks/kl_trace.py`.",
        "",
    ]
    args.out.mkdir(parents=True, exist_ok=True)
    for env, by_algo in sorted(traces.items()):
        lines += [f"## {env}", "", "| variant | kl_target | seeds | updates | in band | median KL / target | final β |"]
        lines.append("|---|---:|---:|---:|---:|---:|---:|")
        for algo, runs in sorted(by_algo.items()):
            fractions = [in_band(t) for _, t in runs]
            ratios = [float(np.median(t["kl"] / t["kl_target"])) for _, t in runs]
            finals = [float(t["kl_coef"][-1]) for _, t in runs]
            lines.append(
                f"| {algo} | {runs[0][1]['kl_target'][0]:g} | {len(runs)} | {len(runs[0][1]['kl'])} | "
                f"{np.mean(fractions):.0%} ± {np.std(fractions):.0%} | {np.mean(ratios):.2f} | "
                + ", ".join(f"{b:.3g}" for b in finals)
                + " |"
            )
        png = args.out / f"{args.name}_kl_{env}.png"
        plot(env, by_algo, png)
        lines += ["", f"![{env} KL and β]({png.name})", ""]
    report = args.out / f"{args.name}_kl.md"
    report.write_text("\n".join(lines))
    print(f"wrote {report}")
    return 0


def plot(env: str, by_algo: dict[str, list[tuple[int, dict[str, np.ndarray]]]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_kl, ax_beta) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for color, (algo, runs) in zip(colors, sorted(by_algo.items())):
        for i, (_seed, trace) in enumerate(sorted(runs, key=lambda r: r[0])):
            label = algo if i == 0 else None
            ax_kl.plot(trace["timesteps"], trace["kl"], color=color, lw=0.7, alpha=0.6, label=label)
            ax_beta.plot(trace["timesteps"], trace["kl_coef"], color=color, lw=0.9, alpha=0.7, label=label)
        target = runs[0][1]["kl_target"][0]
        ax_kl.axhspan(target / TOLERANCE, target * TOLERANCE, color=color, alpha=0.12)
    ax_kl.set_yscale("log")
    ax_kl.set_ylabel("measured KL per update")
    ax_kl.set_title(f"{env}: KL (shaded: each target's band) and β, every seed")
    ax_kl.legend(fontsize=8)
    ax_beta.set_yscale("log")
    ax_beta.set_ylabel("β (kl_coef)")
    ax_beta.set_xlabel("timesteps")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
