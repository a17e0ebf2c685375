"""``python -m rmsim``: the commands of ``rmsim`` a run needs, from the installed package
(no checkout, no Rust toolchain)::

    python -m rmsim scenarios                                  # the bundled scenarios
    python -m rmsim run fig13 --csv fig13.csv                  # rmsim run's CSV, the same text
    python -m rmsim run case17/scenario.json --params case17/params.json --csv run.csv
    python -m rmsim compare fig11 fig13 --csv measures.csv     # rmsim compare --csv's file

A scenario is a file or the name of a bundled one (a file of that name wins). ``run`` writes
exactly what ``rmsim run --csv`` writes, ``compare --csv`` what ``rmsim compare --csv``
writes (without ``--csv`` it prints each run's measures as JSON); the exit status is 0, or 1 after the message
``rmsim`` would print. ``rmsim``'s other commands (figures, claims, tune, task, soak) need
the checkout's command-line tool.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Any, Dict, List, Optional, Sequence, Union

from rmsim import _core, errors, scenarios


def _scenario(name_or_path: str) -> Union[str, Dict[str, Any]]:
    """A path as given when it exists or names a file; otherwise a bundled scenario."""
    if os.path.exists(name_or_path) or scenarios.is_path(name_or_path):
        return name_or_path
    if name_or_path in scenarios.names():
        return scenarios.load(name_or_path)
    return name_or_path


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m rmsim", description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    sub.add_parser("scenarios", help="list the bundled scenarios")
    r = sub.add_parser("run", help="run a scenario into rmsim run's CSV")
    r.add_argument("scenario", help="scenario file, or a bundled scenario's name")
    r.add_argument("--csv", required=True, help="the CSV to write")
    r.add_argument("--params", help="parameter file (JSON); missing fields keep the report's values")
    r.add_argument("--link-friction", choices=["sticking", "discontinuous"])
    r.add_argument("--governor", choices=["off", "on"], help="the command governor, overriding the scenario's")
    r.add_argument("--link-states", choices=["measured", "observed"], help="the link states the modified controller reads")
    c = sub.add_parser("compare", help="the section-5 measures of runs, as rmsim compare --csv writes them")
    c.add_argument("scenarios", nargs="+", help="scenario files or bundled scenarios' names")
    c.add_argument("--csv", help="the CSV to write")
    c.add_argument("--params", help="parameter file (JSON)")
    c.add_argument("--link-friction", choices=["sticking", "discontinuous"])
    c.add_argument("--governor", choices=["off", "on"], help="the command governor, overriding the scenarios'")
    c.add_argument("--link-states", choices=["measured", "observed"], help="the link states the modified controller reads")
    return p


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Runs the command; the exit status."""
    a = _parser().parse_args(argv)
    try:
        if a.command == "scenarios":
            for name in scenarios.names():
                print(name)
        elif a.command == "run":
            _core.write_run_csv(_scenario(a.scenario), a.csv, a.params, a.link_friction, a.governor, a.link_states)
        else:
            rows: List[str] = []
            stopped = 0
            for name in a.scenarios:
                sc = _scenario(name)
                if a.csv:
                    fields = _core.measure_fields(sc, a.params, a.link_friction, a.governor, a.link_states)
                    stopped += not fields.endswith(",")
                    rows.append(f"{json.loads(_core.scenario_json(sc))['name']},{fields}")
                else:
                    m = _core.measures(sc, a.params, a.link_friction, a.governor, a.link_states)
                    stopped += m["stopped"] is not None
                    rows.append(json.dumps(m))
                    print(rows[-1])
            if a.csv:
                with open(a.csv, "w") as f:
                    f.write(f"run,{','.join(_core.MEASURE_COLUMNS)},stopped\n")
                    f.writelines(row + "\n" for row in rows)
            if stopped:
                raise errors.Error(f"{stopped} of {len(rows)} runs stopped before their end (see their rows)")
    except (errors.Error, OSError) as e:
        print(f"rmsim: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
