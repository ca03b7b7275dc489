"""A fuzz campaign from the command line: ``python -m tests.fuzz.campaign --cases 2000 --measurements 1000``.

Prints one line per defect as it is found and the figures at the end (``--report FILE`` writes
them as JSON); ``--only case:12 measurement:3`` reruns single inputs.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

from .harness import DEFECTS, campaign

SEED = 20261215


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seed", type=int, default=SEED)
    parser.add_argument("--cases", type=int, default=200)
    parser.add_argument("--measurements", type=int, default=100)
    parser.add_argument("--every-run", type=int, default=25, help="the whole run command on every N-th input")
    parser.add_argument("--report", type=Path, default=None)
    parser.add_argument("--only", nargs="*", default=None)
    parser.add_argument("--jobs", type=int, default=1, help="inputs run at the same time")
    args = parser.parse_args(argv)

    def progress(done, total, outcomes):
        for o in outcomes:
            if o.category in DEFECTS:
                print(f"[{done}/{total}] {o.input} {o.command}: {o.category.upper()} ({o.base}: {o.mutation})\n    "
                      + o.message.replace("\n", "\n    "), flush=True)
        if done % 50 == 0:
            print(f"[{done}/{total}]", flush=True)

    with tempfile.TemporaryDirectory(prefix="mechsim-fuzz-") as scratch:
        figures = campaign(args.seed, args.cases, args.measurements, Path(scratch), every_run=args.every_run,
                           progress=progress, only=args.only, jobs=args.jobs)
    document = figures.to_dict()
    if args.report:
        args.report.parent.mkdir(parents=True, exist_ok=True)
        args.report.write_text(json.dumps(document, indent=2) + "\n")
    shown = {k: v for k, v in document.items() if k != "defects"}
    print(json.dumps(shown, indent=2))
    return 1 if any(document[k] for k in ("crashes", "hangs", "silent_passes", "unclean_messages", "leaked_warnings")) else 0


if __name__ == "__main__":
    sys.exit(main())
