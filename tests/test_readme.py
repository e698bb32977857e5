"""The README's generated tables match the code that defines topics and parameters."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_readme_tables_are_current():
    res = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'gen_readme_tables.py'),
                          '--check'])
    assert res.returncode == 0, 'README tables are stale: run scripts/gen_readme_tables.py'
