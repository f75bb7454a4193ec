"""Statistics and verdicts: spreads over seeds, bootstrap bands, and the thesis's claims decided or not."""

from __future__ import annotations

import numpy as np

from .gather import ALGOS, Study, TrainingSummary


def spread(values: list[float], digits: int = 1) -> str:
    """``mean ± std`` over seeds (``mean`` alone for one seed)."""
    if not values:
        return "-"
    if len(values) == 1:
        return f"{values[0]:.{digits}f}"
    return f"{np.mean(values):.{digits}f} ± {np.std(values, ddof=1):.{digits}f}"


def groups(summaries: list[TrainingSummary]) -> dict[tuple[str, str], list[TrainingSummary]]:
    out: dict[tuple[str, str], list[TrainingSummary]] = {}
    def order(s: TrainingSummary) -> tuple:
        return ALGOS.index(s.algo), {"thesis": 0, "tuned": 1}.get(s.preset, 2), s.preset, s.seed

    for s in sorted(summaries, key=order):
        out.setdefault((s.algo, s.preset), []).append(s)
    return out


def bootstrap_band(curves: np.ndarray, rng: np.random.Generator, draws: int = 2_000) -> tuple[np.ndarray, np.ndarray]:
    """95% bootstrap interval of the mean over seeds (rows) at every step (columns)."""
    picks = rng.integers(0, len(curves), size=(draws, len(curves)))
    means = curves[picks].mean(axis=1)
    return np.percentile(means, 2.5, axis=0), np.percentile(means, 97.5, axis=0)


def claim(text: str, holds: bool | None, evidence: str) -> str:
    """One verdict line; ``holds=None`` when the runs cannot decide the claim."""
    outcome = {True: "holds", False: "does not hold", None: "cannot be decided"}[holds]
    return f"- {text}: **{outcome}** ({evidence})."


def greater(a: list[float], b: list[float]) -> bool | None:
    """Whether ``a``'s mean exceeds ``b``'s by more than twice the standard error of the difference.

    False when ``b``'s exceeds ``a``'s that way, None when the difference lies within the spread over
    seeds. With a single seed on either side there is no spread, and the means decide.
    """
    difference = float(np.mean(a) - np.mean(b))
    if len(a) < 2 or len(b) < 2:
        return difference > 0
    error = float(np.sqrt(np.var(a, ddof=1) / len(a) + np.var(b, ddof=1) / len(b)))
    if abs(difference) <= 2 * error:
        return None
    return difference > 0


def verdict(study: Study, summaries: list[TrainingSummary], transfers: dict[str, dict], baseline: dict) -> str:
    """The thesis's claims, each decided by the runs or not (the table-5 claim only where the thesis has figures)."""
    by = groups(summaries)
    lines = []
    within = "within the spread over seeds"

    def transfer_values(algo: str, preset: str, world: str, key: str = "average_reward") -> list[float]:
        return [world_rows(transfers[s.name])[world][key] for s in by.get((algo, preset), [])]

    def transfer_mean(algo: str, preset: str, world: str, key: str = "average_reward") -> float | None:
        values = transfer_values(algo, preset, world, key)
        return float(np.mean(values)) if values else None

    for preset in ("thesis", "tuned"):
        td3, ddpg = by.get(("td3", preset)), by.get(("ddpg", preset))
        if not (td3 and ddpg):
            continue
        td3_rate, ddpg_rate = (sum(s.drove_to_goal for s in runs) / len(runs) for runs in (td3, ddpg))
        evidence = (f"{sum(s.drove_to_goal for s in td3)} of {len(td3)} TD3 runs against "
                    f"{sum(s.drove_to_goal for s in ddpg)} of {len(ddpg)} DDPG runs")
        neither = td3_rate == ddpg_rate == 0
        lines.append(claim(f"TD3 learns to reach the goal at least as reliably as DDPG ({preset} preset)",
                           None if neither else td3_rate >= ddpg_rate,
                           evidence + (": neither learnt it" if neither else "")))

        td3_avg, ddpg_avg = [s.max_avg_reward for s in td3], [s.max_avg_reward for s in ddpg]
        higher = greater(td3_avg, ddpg_avg)
        lines.append(claim(f"TD3 trains to a higher max average reward than DDPG ({preset} preset)", higher,
                           f"{np.mean(td3_avg):.1f} against {np.mean(ddpg_avg):.1f}"
                           + (f", {within}" if higher is None else "")))

        per_world = []
        for world in study.unseen:
            td3_w, ddpg_w = transfer_values("td3", preset, world), transfer_values("ddpg", preset, world)
            per_world.append((world, np.mean(td3_w), np.mean(ddpg_w), greater(td3_w, ddpg_w)))
        beats = (False if any(g is False for *_, g in per_world)
                 else True if all(g for *_, g in per_world) else None)
        lines.append(claim(f"TD3 beats DDPG in every unseen world ({preset} preset)", beats,
                           "; ".join(f"{w} {t:.1f} against {d:.1f}" + (f", {within}" if g is None else "")
                                     for w, t, d, g in per_world)))
    for preset in ("thesis", "tuned"):
        rewards = [transfer_mean("td3", preset, w) for w in study.unseen]
        success = [transfer_mean("td3", preset, w, "success_rate") for w in study.unseen]
        if None not in rewards and all((w, "td3") in study.table5 for w in study.unseen):
            thesis = [study.table5[(w, "td3")] for w in study.unseen]
            lines.append(claim(f"TD3 ({preset}) reaches the thesis's table 5 rewards in the unseen worlds",
                               all(r >= t for r, t in zip(rewards, thesis, strict=True)),
                               ", ".join(f"{r:.1f} vs {t}" for r, t in zip(rewards, thesis, strict=True))
                               + f"; success {', '.join(f'{100 * s:.0f}%' for s in success)}"))
    scripted = [world_rows(baseline)[w]["average_reward"] for w in study.unseen]
    best_td3 = [max((transfer_mean("td3", p, w) or -np.inf) for p in ("thesis", "tuned")) for w in study.unseen]
    lines.append(claim("the best learned TD3 beats the hand-written controller in the unseen worlds",
                       all(t > s for t, s in zip(best_td3, scripted, strict=True)),
                       ", ".join(f"{t:.1f} vs {s:.1f}" for t, s in zip(best_td3, scripted, strict=True))))
    return "\n".join(lines)


def world_rows(transfer: dict) -> dict[str, dict]:
    return {row["world"]: row for row in transfer["rows"]}
