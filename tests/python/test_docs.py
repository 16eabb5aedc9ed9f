"""The Python blocks of README.md and docs/tutorial.md run and print what the text shows (docs/testing.md).

Every ```python block of a page runs, the page's blocks in order in one namespace (as a reader would
type them), in a fresh temporary folder. A ```text block that follows a python block (blank lines
between allowed) is that block's standard output, compared as doctest compares, with `...` matching
any text (trailing spaces and blank lines at the end are ignored). Blocks in other languages (sh, yaml, cpp) are not run here; the cpp ones compile and run in
ctest (tests/cpp/CMakeLists.txt).
"""
import contextlib
import doctest
import io
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAGES = ("README.md", "docs/tutorial.md")
FENCE = re.compile(r"^```(\S*)\s*$")


def code_blocks(text):
    """(language, first line number of the code, code) of every fenced block at the line start."""
    blocks, language, start, lines = [], None, 0, []
    for number, line in enumerate(text.splitlines(), start=1):
        fence = FENCE.match(line)
        if language is None and fence:
            language, start, lines = fence.group(1), number + 1, []
        elif language is not None and line.startswith("```"):
            blocks.append((language, start, "\n".join(lines) + "\n"))
            language = None
        elif language is not None:
            lines.append(line)
    if language is not None:
        raise ValueError(f"a block opened at line {start - 1} is never closed")
    return blocks


def runnable(text):
    """(line, code, expected output or None) of every python block, the expected output from a text block right after it."""
    blocks = code_blocks(text)
    lines = text.splitlines()
    found = []
    for i, (language, start, code) in enumerate(blocks):
        if language != "python":
            continue
        expected = None
        if i + 1 < len(blocks) and blocks[i + 1][0] == "text":
            end = start + code.count("\n")  # the closing fence's line number
            between = lines[end:blocks[i + 1][1] - 2]
            if not any(line.strip() for line in between):
                expected = blocks[i + 1][2]
        found.append((start, code, expected))
    return found


def normalized(text):
    """Text without trailing spaces on its lines and with one final newline: what a page can show."""
    return "\n".join(line.rstrip() for line in text.rstrip().splitlines()) + "\n"


def run_page(root, page):
    """Runs every python block of root/page; fails naming the block's line."""
    namespace = {"__name__": "__doc_page__"}
    blocks = runnable((root / page).read_text(encoding="utf-8"))
    checker = doctest.OutputChecker()
    for start, code, expected in blocks:
        # Padding puts tracebacks on the page's own line numbers.
        compiled = compile("\n" * (start - 1) + code, f"{page}", "exec")
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compiled, namespace)  # noqa: S102 - the page's own code
        if expected is not None and not checker.check_output(normalized(expected), normalized(out.getvalue()),
                                                             doctest.ELLIPSIS):
            pytest.fail(f"{page}:{start}: the block printed\n{out.getvalue()}\nbut the page shows\n{expected}")
    return blocks


@pytest.mark.parametrize("page", PAGES)
def test_page_blocks_run_and_print_what_the_page_shows(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    blocks = run_page(ROOT, page)
    assert blocks, f"{page} has no python block"
    assert any(expected for _, _, expected in blocks), f"{page} shows no output to check"


def test_a_block_whose_output_differs_fails(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("```python\nprint(1 + 1)\n```\n\n```text\n3\n```\n", encoding="utf-8")
    with pytest.raises(pytest.fail.Exception, match=r"page.md:2: the block printed\n2"):
        run_page(tmp_path, "page.md")


def test_a_block_that_raises_fails_on_its_page_line(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("text\n\n```python\nx = 1\nraise ValueError(x)\n```\n", encoding="utf-8")
    with pytest.raises(ValueError) as error:
        run_page(tmp_path, "page.md")
    assert error.traceback[-1].lineno + 1 == 5


def test_blocks_parse():
    text = "a\n```python\nx = 1\n```\n```text\n1\n```\n```sh\nls\n```\n    ```python\n"
    assert code_blocks(text) == [("python", 3, "x = 1\n"), ("text", 6, "1\n"), ("sh", 9, "ls\n")]
    assert runnable(text) == [(3, "x = 1\n", "1\n")]
    with pytest.raises(ValueError, match="line 2 is never closed"):
        code_blocks("a\n```python\nx = 1\n")
