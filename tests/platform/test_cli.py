"""The ``fogpilot`` command: every registered command exists and teaches with --help."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

from fogpilot.cli import COMMANDS, GROUPS, build_parser, main

MODULES = [module for module, _ in COMMANDS.values()] + [
    module for _, members in GROUPS.values() for module, _ in members.values()
]


@pytest.mark.parametrize("module_name", MODULES)
def test_every_registered_command_module_exists(module_name: str) -> None:
    module = importlib.import_module(module_name)
    assert callable(module.add_arguments) and callable(module.run)
    assert module.__doc__ and len(module.__doc__.strip()) > 40, "--help needs a description"


def test_top_level_help_lists_everything_without_importing_it() -> None:
    text = build_parser([]).format_help()
    for name in [*COMMANDS, *GROUPS]:
        assert name in text


def test_help_of_one_command_imports_only_that_command() -> None:
    code = (
        "import sys; from fogpilot.cli import build_parser; build_parser(['router']);"
        "print('fogpilot.services.gesture.cli' in sys.modules, "
        "'fogpilot.services.router.main' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.split()
    assert out == ["False", "True"]


def test_no_command_prints_help_and_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([]) == 2
    assert "COMMAND" in capsys.readouterr().err
