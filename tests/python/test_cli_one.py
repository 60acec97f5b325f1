"""One command line: every tool is an `inrmotion` sub-command, and the old `python -m inrmotion.<module>` entries
run that same sub-command (inrmotion/cli.py, MODULE_COMMANDS) — the same flags, the same --force output checks.
Every command the repository's prose gives (README, reports/README.md, docs/*.md: fenced blocks and inline
code) parses with the real parser; nothing is executed."""

from __future__ import annotations

import importlib
import re
import shlex
from pathlib import Path

import pytest

from inrmotion.cli import MODULE_COMMANDS, build_parser, main

ROOT = Path(__file__).resolve().parents[2]
# `python -m` modules that still build a parser of their own, and why (each to become a sub-command).
OWN_PARSER = {
    "inrmotion.evaluate.report": "its `main` predates `inrmotion report` (same flags, evaluate/cli.py)",
    "inrmotion.evaluate.completion": "a new measurement tool, not yet a sub-command",
}
PROSE = [ROOT / "README.md", ROOT / "reports" / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


@pytest.mark.parametrize("module", sorted(MODULE_COMMANDS))
def test_each_module_entry_runs_its_subcommand(module, capsys):
    helps = []
    for run in (importlib.import_module(module).main, lambda argv: main([*MODULE_COMMANDS[module], *argv])):
        with pytest.raises(SystemExit) as exit_:
            run(["--help"])
        assert exit_.value.code == 0
        helps.append(capsys.readouterr().out)
    assert helps[0].startswith("usage: inrmotion " + MODULE_COMMANDS[module][0]), helps[0][:200]
    assert helps[0] == helps[1], f"python -m {module} is not `inrmotion {' '.join(MODULE_COMMANDS[module])}`"


def test_no_other_module_keeps_a_parser_of_its_own():
    own = set()
    for path in (ROOT / "python" / "inrmotion").rglob("*.py"):
        if path.name in ("cli.py", "__main__.py") or "ArgumentParser(" not in path.read_text():
            continue
        module = ".".join(path.relative_to(ROOT / "python").with_suffix("").parts)
        own.add(module)
    assert own <= set(OWN_PARSER), f"a tool with its own parser; make it an inrmotion sub-command: {own - set(OWN_PARSER)}"


def test_the_ablation_tables_the_parser_offers_are_the_tables():
    from inrmotion.evaluate.ablations import TABLES
    from inrmotion.evaluate.cli import ABLATION_TABLES

    assert sorted(ABLATION_TABLES) == sorted(TABLES)


@pytest.mark.parametrize("entry", ["inrmotion", "python -m"])
def test_ablations_never_replace_an_output_without_force(tmp_path, capsys, entry):
    out = tmp_path / "ablations.md"
    out.write_text("keep me\n")
    run = main if entry == "inrmotion" else (lambda argv: importlib.import_module(
        "inrmotion.evaluate.ablations").main(argv[1:]))
    # A training run is refused before anything loads, for the Markdown and for its JSON beside it.
    assert run(["ablations", "--out", str(out), "--only", "gmm"]) == 2
    assert "--force" in capsys.readouterr().err
    out.unlink()
    out.with_suffix(".json").write_text("{}\n")
    assert run(["ablations", "--out", str(out), "--only", "gmm"]) == 2
    assert out.with_suffix(".json").read_text() == "{}\n" and not out.exists()
    # Re-rendering writes only the Markdown: refused over a file, done with --force — the committed report.
    out.write_text("keep me\n")
    assert run(["ablations", "--out", str(out), "--from-json", str(ROOT / "reports" / "ablations.json")]) == 2
    assert out.read_text() == "keep me\n"
    assert run(["ablations", "--out", str(out), "--from-json", str(ROOT / "reports" / "ablations.json"), "--force"]) == 0
    assert out.read_text() == (ROOT / "reports" / "ablations.md").read_text()


def test_comparison_and_report_keep_an_existing_out(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(ROOT)  # the comparison names its inputs as given: the committed one was run from the root
    results = [f"reports/default-{n}.json" for n in ("mlp", "transformer", "actor", "actor-budget")]
    for command in ("comparison", "report"):
        out = tmp_path / f"{command}.md"
        out.write_text("keep me\n")
        assert main([command, *results, "--out", str(out)]) == 2
        assert out.read_text() == "keep me\n" and "--force" in capsys.readouterr().err
        assert main([command, *results, "--out", str(out), "--force"]) == 0
    assert (tmp_path / "comparison.md").read_text() == (ROOT / "reports" / "actor-comparison.md").read_text()


def _commands(text: str) -> list[tuple[str, bool]]:
    """Command lines in Markdown, each with whether it is a whole command: every line of a fenced block (whole),
    and every inline code span that runs inrmotion with at least one flag (a bare `inrmotion fit` in prose names
    the command; a span may also be a fragment, `inrmotion fit --conditioning length`, that leaves out required
    flags). Usage synopses ([--flag X]), elided or annotated ones (…, "(an unknown field)") and messages
    (`inrmotion train: error: …`) are not command lines."""
    found = []
    for block in re.findall(r"```[a-z]*\n(.*?)```", text, flags=re.S):
        found += [(line, True) for line in block.replace("\\\n", " ").splitlines()]
    prose = re.sub(r"```.*?```", "", text, flags=re.S)
    found += [(span.replace("\n", " "), False) for span in re.findall(r"`([^`]+)`", prose)]
    return [(c.split(" #")[0].strip(), whole) for c, whole in found
            if re.search(r"(^|[\s/])inrmotion(\s|$)|-m inrmotion[.\s]", c) and " --" in c
            and not re.search(r"…|\[--|\(|inrmotion [a-z-]+:", c)]
def _subcommand_words(words: list[str]) -> list[str] | None:
    """The sub-command's words of a command line, or None when it does not run the CLI."""
    for i, w in enumerate(words):
        if w == "inrmotion" or w.endswith("/inrmotion"):
            return words[i + 1:]
        if w == "-m" and i + 1 < len(words) and words[i + 1].startswith("inrmotion"):
            module = words[i + 1]
            if module == "inrmotion":
                return words[i + 2:]
            if module in OWN_PARSER:
                return None
            assert module in MODULE_COMMANDS, f"python -m {module} is no inrmotion entry"
            return [*MODULE_COMMANDS[module], *words[i + 2:]]
    return None


@pytest.mark.parametrize("doc", PROSE, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_command_in_the_prose_parses(doc, capsys):
    parser = build_parser()
    for line, whole in _commands(doc.read_text()):
        for part in re.split(r"&&|;|\|", line):
            words = _subcommand_words(shlex.split(part))
            if words is None:
                continue
            # Placeholders (`--length L`, `--run RUN`) stand for a value: any value of the right kind parses.
            words = ["1" if re.fullmatch(r"[A-Z][A-Z_]*", w) else w for w in words]
            try:
                parser.parse_args(words)
            except SystemExit as exit_:
                err = capsys.readouterr().err
                fragment = not whole and "the following arguments are required" in err
                if exit_.code != 0 and not fragment:  # --help exits 0
                    pytest.fail(f"{doc.relative_to(ROOT)}: `{part.strip()}` does not parse: {err.strip()[-300:]}")


def test_the_reproduce_commands_are_found():
    """The prose scan sees the commands it is meant to check (it cannot pass by finding none)."""
    lines = [c for c, _ in _commands((ROOT / "reports" / "README.md").read_text())]
    assert any("ablations" in line and "--transformer-rows" in line for line in lines), lines
    assert any("evaluate --run" in line for line in lines), lines
    assert len([c for doc in PROSE for c in _commands(doc.read_text())]) >= 30
