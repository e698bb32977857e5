"""The test-wide settings of the root conftest.py hold what they name."""
import ast
import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _root_conftest():
    """The repository's own conftest.py (``import conftest`` may find a package's)."""
    spec = importlib.util.spec_from_file_location('root_conftest', ROOT / 'conftest.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_timing_entry_names_a_test_that_exists():
    """A renamed or moved timing-sensitive test would silently leave the one-at-a-time group
    of ``make test``'s two workers (and run beside another one)."""
    missing = []
    for entry in _root_conftest().TIMING_TESTS:
        path, _, function = entry.partition('::')
        file = ROOT / path
        if not file.is_file():
            missing.append(entry)
            continue
        if function:
            names = {n.name for n in ast.parse(file.read_text()).body
                     if isinstance(n, ast.FunctionDef)}
            if function not in names:
                missing.append(entry)
    assert not missing, missing


def test_a_timing_file_and_one_test_of_a_split_file_are_in_the_group():
    conf = _root_conftest()
    assert conf.is_timing('tests/test_faults.py', 'test_anything')
    assert conf.is_timing('tests/test_own_node.py',
                          'test_two_copies_of_one_node_started_together_leave_exactly_one')
    assert not conf.is_timing('tests/test_own_node.py',
                              'test_the_readme_commands_fly_your_own_node_with_the_launchers_'
                              'recorder')
    assert not conf.is_timing('tests/test_batch_engine.py', 'test_anchor_through_the_batch')


def test_a_timing_test_that_fails_once_is_rerun_and_one_that_always_fails_fails(tmp_path):
    """The rerun of ``TIMING_TESTS`` (pytest-rerunfailures): run in a pytest of its own on a
    copy of the root conftest.py whose timing list names the two toy tests below."""
    import subprocess
    import sys

    text = (ROOT / 'conftest.py').read_text()
    start = text.index('TIMING_TESTS = frozenset({')
    end = text.index('})', start) + 2
    (tmp_path / 'conftest.py').write_text(
        text[:start] + "TIMING_TESTS = frozenset({'test_toy.py'})" + text[end:])
    (tmp_path / 'test_toy.py').write_text(
        'from pathlib import Path\n\n\n'
        'def test_fails_the_first_time(tmp_path_factory):\n'
        "    mark = Path(__file__).with_name('ran')\n"
        '    first = not mark.exists()\n'
        "    mark.write_text('x')\n"
        '    assert not first\n\n\n'
        'def test_always_fails():\n'
        '    assert False\n')
    res = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider',
                          str(tmp_path)], cwd=tmp_path, capture_output=True, text=True,
                         timeout=120)
    summary = res.stdout.strip().splitlines()[-1]
    assert res.returncode == 1, res.stdout
    assert '1 failed' in summary and '1 passed' in summary and '2 rerun' in summary, summary
