"""The Python examples of the READMEs run as written."""

import pathlib
import re

import pytest

HERE = pathlib.Path(__file__).resolve().parent


def python_blocks(path):
    return re.findall(r"```python\n(.*?)```", path.read_text(encoding="utf-8"), flags=re.S)


@pytest.mark.parametrize("readme", [HERE.parent / "README.md", HERE.parent.parent / "README.md"])
def test_readme_python_examples_run(readme, capsys):
    if not readme.exists():
        pytest.skip(f"{readme} is not in this checkout")
    blocks = python_blocks(readme)
    assert blocks, f"{readme} has no Python example"
    for code in blocks:
        exec(compile(code, str(readme), "exec"), {})
    assert capsys.readouterr().out.strip()


def test_module_doctests():
    import doctest

    import friction_toolkit.control
    import friction_toolkit.experiments
    import friction_toolkit.models
    import friction_toolkit.observers

    for m in (friction_toolkit.control, friction_toolkit.models, friction_toolkit.observers, friction_toolkit.experiments):
        failed, tried = doctest.testmod(m)
        assert tried > 0 and failed == 0, m.__name__
