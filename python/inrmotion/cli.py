"""`inrmotion` command line: one sub-command per pipeline task.

Each stage owns its sub-commands in `<stage>/cli.py` with a `register(subparsers)` function, so this file
only wires them together in pipeline order. Building the parser imports no torch: `--help` and argument
errors come back at once, and each command imports what it needs when it runs.
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import shlex
import sys

from inrmotion.errors import UserError

# Pipeline order: data -> train -> generative -> export -> evaluate.
STAGE_CLIS = (
    "inrmotion.data.cli",
    "inrmotion.train.cli",
    "inrmotion.generative.cli",
    "inrmotion.export.cli",
    "inrmotion.evaluate.cli",
)


# The `python -m inrmotion.<module>` entries that predate the sub-commands, and the sub-command each one runs:
# one parser, one behaviour (the same --force output checks, the same error lines).
MODULE_COMMANDS = {
    "inrmotion.data.cmu_vendor": ("data", "cmu-vendor"),
    "inrmotion.evaluate.ablations": ("ablations",),
    "inrmotion.evaluate.comparison": ("comparison",),
    "inrmotion.export.vectors": ("vectors",),
    "inrmotion.export.actor_vectors": ("actor-vectors",),
    "inrmotion.export.bench_decode": ("bench", "decode"),
}


class CommandParser(argparse.ArgumentParser):
    """A parser whose sub-commands report their own unknown flags: `inrmotion export --rnu x` prints export's
    usage and the nearest flag, not the top-level usage (argparse's default hands extras up to the root)."""

    def parse_known_args(self, args=None, namespace=None):
        namespace, extras = super().parse_known_args(args, namespace)
        if extras and self._subparsers is None:  # a leaf command: the extras are this command's mistakes
            self.error(self._unrecognized(extras))
        return namespace, extras

    def _unrecognized(self, extras: list[str]) -> str:
        flags = [s for a in self._actions for s in a.option_strings]
        hints = []
        for e in extras:
            if e.startswith("-"):
                near = difflib.get_close_matches(e.split("=", 1)[0], flags, n=1, cutoff=0.6)
                if near:
                    hints.append(f"{e.split('=', 1)[0]} → did you mean {near[0]}?")
        return "unrecognized arguments: " + " ".join(extras) + (f" ({'; '.join(hints)})" if hints else "")


def build_parser() -> argparse.ArgumentParser:
    parser = CommandParser(prog="inrmotion", description="INR-Motion: train, fit, sample, export and evaluate "
                           "implicit-neural-representation motion models (one sub-command per pipeline step).",
                           epilog="Each command's options: inrmotion COMMAND --help. The ten-minute path from a "
                                  "fresh clone to your own model in the app: docs/README.md.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in STAGE_CLIS:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    args.command_line = "inrmotion " + shlex.join(argv)  # for messages that say how to continue
    try:
        result = args.func(args)
    except UserError as err:
        print(f"inrmotion {args.command}: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # train reports its own resume line; the others write atomically
        print(f"\ninrmotion {args.command}: interrupted; every file is either complete or untouched "
              "(writes are atomic); run the command again", file=sys.stderr)
        return 130
    return int(result or 0)


def run_module(module: str, argv: list[str] | None = None) -> int:
    """What `python -m <module>` runs: its sub-command, with the module's arguments."""
    return main([*MODULE_COMMANDS[module], *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    sys.exit(main())
