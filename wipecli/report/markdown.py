"""``report.md``: the plan report for a person, beside ``outcome.png``."""

from __future__ import annotations

from typing import Any

from wipecli.motion.action_motion import ABANDONED_WHY
from wipecli.validation.report import TCP_DEVIATION, TCP_DEVIATION_BAND, UNCHECKED_TCP


def _pct(value: float | None) -> str:
    return "–" if value is None else f"{100.0 * value:.1f} %"


def _num(value: float | None, unit: str) -> str:
    return "–" if value is None else f"{value:.2f} {unit}"


def _mm(value: float | None) -> float | None:
    return None if value is None else 1000.0 * value


def nothing_wiped(data: dict[str, Any]) -> str:
    """What a plan without a wiping action did, or '' (its performance, 100 %, is vacuous)."""
    if data["actions"]:
        return ""
    if not data["plan"]:
        return "the goal already holds: nothing to plan"
    return "the plan has no absorb, collect or skim: nothing to wipe"


def _execution_lines(shares: dict[str, Any], total: float | None) -> list[str]:
    """The section on where the execution time goes (``report.json``'s ``execution``)."""
    seconds = {k: v for k, v in shares["by_segment_kind_s"].items() if v > 0.0}
    if shares["unlabelled_s"] > 0.0:
        seconds["(no segment)"] = shares["unlabelled_s"]
    if not seconds:
        return []
    whole = total or sum(seconds.values()) or 1.0
    lines = ["", "## Where the execution time goes", "", "| segments | seconds | share |"]
    lines.append("|---|---|---|")
    lines += [f"| {k} | {v:.2f} | {100 * v / whole:.0f} % |" for k, v in seconds.items()]
    runs = shares["contact_runs"]
    if runs is None:  # a file without segment labels
        return [*lines, "", "The trajectory labels no segments: it tells no contact runs."]
    note = [f"{runs} contact run{'' if runs == 1 else 's'}"]
    if shares["turning_in_contact_s"] is not None:
        note.append(f"{shares['turning_in_contact_s']:.2f} s of contact turning the tool in place")
    if runs > 1:
        note.append(
            f"{shares['between_contact_runs_s']:.2f} s between contact runs "
            "(retracts, transits, approaches and any base moves)"
        )
    return [*lines, "", ", ".join(note) + "."]


def _tool_change_lines(plan: list[str]) -> list[str]:
    """Say that a plan's tool changes (a grasp after the first) take no time: the
    trajectory has no motion for them."""
    changes = sum(step.startswith("grasp(") for step in plan) - 1
    if changes < 1:
        return []
    times = "once" if changes == 1 else f"{changes} times"
    return [
        "",
        f"The plan changes tools {times}: each wiping step moves with its own tool in hand, "
        "and the trajectory has no motion to a tool rack, so the execution time counts none "
        "for a change.",
    ]


def markdown_report(data: dict[str, Any], picture: str = "outcome.png") -> str:
    """Render a report object (``report.json``'s content) as Markdown."""
    metrics = data["metrics"]
    steps = " → ".join(f"`{s}`" for s in data["plan"]) or "empty"
    lines = [
        f"# wipecli {'replay' if data['mode'] == 'replay' else 'plan'}: {data['task']}",
        "",
        f"- goal: `{data['goal']}`",
        f"- mode: {data['mode']}, strategy: {data['strategy']}, seed: {data['seed']}",
        f"- symbolic plan: {steps}",
        f"- verdict: {'success' if data['ok'] else 'FAILED'}",
    ]
    lines += [f"  - {problem}" for problem in data["problems"]]
    lines += ["", "## Result", ""]
    if not data["actions"]:
        lines.append(nothing_wiped(data).capitalize() + ".")
    else:
        lines += [
            "| action | medium | surface | performance | Cartesian distance | execution "
            "| nodes valid / generated | rejected | reached | abandoned |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
    for a in data["actions"]:
        n = a.get("nodes")
        m = a["metrics"]
        cells = [
            a["action"],
            a["medium"],
            a["surface"],
            _pct(m["performance"]),
            _num(m["cartesian_distance_m"], "m"),
            _num(m["execution_time_s"], "s"),
        ]
        if n is None:
            cells += ["–"] * 4
        else:
            cells += [
                f"{n['valid']} / {n['generated']}",
                str(n["rejected"]),
                str(n["reached"]),
                str(n["abandoned"]),
            ]
        lines.append("| " + " | ".join(cells) + " |")
    overall = [
        f"Overall performance {_pct(metrics['performance'])}",
        f"Cartesian distance {_num(metrics['cartesian_distance_m'], 'm')}",
    ]
    if metrics["computation_time_s"] is not None:  # None for a replay: nothing was planned
        overall.append(f"computation {metrics['computation_time_s']:.3f} s")
    if metrics["execution_time_s"] is not None:
        overall.append(f"execution {metrics['execution_time_s']:.2f} s")
    lines += ["", ", ".join(overall) + "."]
    for a in data["actions"]:
        if a["action"] == "skim":
            edges = ", ".join(f"{k}: {v}" for k, v in a["off_by_edge"].items())
            lines += [
                "",
                f"Skim of {a['medium']}: {_pct(a['metrics']['performance'])} pushed off any "
                f"edge, {_pct(a['performance_allowed_edges'])} off the allowed edges "
                f"(per edge: {edges}).",
            ]
        if a.get("rejected_by"):
            by = ", ".join(f"{k} ({v})" for k, v in a["rejected_by"].items())
            lines += ["", f"Nodes of {a['action']} rejected by the collision sphere: {by}."]
        for key, nodes in a.get("abandoned_why", {}).items():
            lines += ["", f"Nodes of {a['action']} abandoned {ABANDONED_WHY[key]}: {nodes}."]
        if a.get("disconnected_nodes"):
            lines += ["", f"Disconnected nodes of {a['action']}: {a['disconnected_nodes']}."]
        if a.get("unreached_nodes"):
            lines += [
                "",
                f"Nodes of {a['action']} never reached though the arm reaches them (cut from "
                f"the end of a branch it could not rise from): {a['unreached_nodes']}.",
            ]
        cut = [e for e in a.get("unswept_edges", []) if e in a.get("cut_edges", [])]
        split = [e for e in a.get("unswept_edges", []) if e not in cut]
        for edges, what, why in (
            (split, "that whole-body resolution could not sweep",
             "the branch lifts off before each and goes on after it, so what lies on them "
             "is not moved"),
            (cut, "cut from the end of a contact run the arm could not rise from",
             "the run lifts off before them, so what it pushes stays where it lifts off and "
             "what lies on them is not moved"),
        ):  # fmt: skip
            if edges:
                listed = ", ".join(f"{i}→{j}" for i, j in edges)
                lines += ["", f"SDG edges of {a['action']} {what} ({len(edges)}; {why}): {listed}."]
        if a.get("unreached_goals"):
            lines += [
                "",
                f"Goal nodes of {a['action']} the tool never reached: {a['unreached_goals']} "
                "(what their branches carry stops short of them).",
            ]
    if data.get("execution"):
        lines += _execution_lines(data["execution"], metrics["execution_time_s"])
        lines += _tool_change_lines(data["plan"])
    validation = data.get("validation")
    if validation is not None:
        deviation = validation["max_tcp_deviation_m"]
        lines += [
            "",
            "## Validation",
            "",
            f"{'valid' if validation['ok'] else 'INVALID'}: {validation['collisions']} "
            f"collisions, {validation['limit_violations']} limit violations, "
            + (
                UNCHECKED_TCP
                if deviation is None
                else f"{TCP_DEVIATION} {_num(_mm(deviation), 'mm')} ({TCP_DEVIATION_BAND})"
            )
            + ".",
        ]
        for v in validation["violations"][:20]:
            lines.append(f"- point {v['index']}: {v['kind']} {v.get('detail', '')}")
    lines += ["", "## Particles", "", "| medium | on | absorbed | off |", "|---|---|---|---|"]
    for name, counts in data["particles"].items():
        lines.append(f"| {name} | {counts['on']} | {counts['absorbed']} | {counts['off']} |")
    if "alternatives" in data:
        lines += ["", "## Strategies compared (`--strategy auto`)", ""]
        lines += [
            "Ranked by validity, then performance, then execution time (Cartesian: distance).",
            "",
            "| strategy | valid | performance | Cartesian distance | execution | computation |",
            "|---|---|---|---|---|---|",
        ]
        for alt in data["alternatives"]:
            valid = {True: "yes", False: "NO", None: "–"}[alt.get("valid")]
            lines.append(
                f"| {alt['strategy']} | {valid} | {_pct(alt['performance'])} "
                f"| {_num(alt['cartesian_distance_m'], 'm')} "
                f"| {_num(alt.get('execution_time_s'), 's')} "
                f"| {_num(alt.get('computation_time_s'), 's')} |"
            )
    lines += ["", f"![outcome]({picture})", ""]
    return "\n".join(lines)
