"""scripts/make_bags.py regenerates the bag shipped in src/cohab_bringup/bags byte for byte."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / 'src' / 'cohab_bringup' / 'bags' / 'usar_observations'


def test_make_bags_regenerates_the_shipped_bag(tmp_path: Path) -> None:
    out = tmp_path / 'usar_observations'
    subprocess.run([sys.executable, str(ROOT / 'scripts' / 'make_bags.py'), '--out', str(out)],
                   check=True, capture_output=True, text=True, timeout=120)
    for name in ('metadata.yaml', 'usar_observations.mcap'):
        assert (out / name).read_bytes() == (SHIPPED / name).read_bytes(), name
