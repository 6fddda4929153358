"""The ``wavecontrol`` command: reproduce the paper, list and run examples."""

from __future__ import annotations

import argparse
import os
import sys

from . import __version__, paper


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="wavecontrol",
        description="Delayed block diagrams and wave-variable channels on "
                    "python-control.")
    ap.add_argument("--version", action="version",
                    version=f"wavecontrol {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("paper", help="reproduce every figure of the paper "
                       "and print the table of its claims")
    sub.add_parser("list", help="list the examples")
    r = sub.add_parser("run", help="run one example, print its claims")
    r.add_argument("name", help="an example name (see: wavecontrol list)")
    for q in (p, r):
        q.add_argument("--out", default="out", help="folder for the figure "
                       "files (default: out)")
        q.add_argument("--quick", action="store_true",
                       help="reduced resolution (same claims, coarser "
                       "figures)")
        q.add_argument("--format", dest="fmt", default="png",
                       choices=paper.FORMATS,
                       help="file format of the figures (default: png)")
    a = ap.parse_args(argv)
    if a.command == "list":
        for n, title in paper.entries(extensions=False).items():
            print(f"{n:24s} {title}")
        print("\nextensions (beyond the paper)")
        for n, title in paper.extensions().items():
            print(f"{n:24s} {title}")
        return 0
    try:
        os.makedirs(a.out, exist_ok=True)
    except OSError as exc:
        print(f"wavecontrol: cannot create the output folder {a.out!r} "
              f"({exc.strerror or exc}); give another with --out",
              file=sys.stderr)
        return 2
    if a.command == "run":
        try:
            results = [paper.run(a.name, a.out, a.quick, fmt=a.fmt)]
        except ValueError as exc:
            print(f"wavecontrol: {exc}", file=sys.stderr)
            return 2
    else:
        # one "[i/N] name ..." line per entry on stderr, terminal or log
        # (stdout keeps only the claims table and the summary)
        results = paper.reproduce(a.out, a.quick, progress=True, fmt=a.fmt)
    print(paper.claims_table(results))
    nfig = sum(len(x.figures) for x in results)
    bad = [c for x in results for c in x.claims if not c.holds]
    print(f"\n{nfig} figure(s) written to {a.out}; "
          f"{sum(len(x.claims) for x in results) - len(bad)} claim(s) hold, "
          f"{len(bad)} fail.")
    return 1 if bad else 0


if __name__ == "__main__":      # pragma: no cover
    sys.exit(main())
