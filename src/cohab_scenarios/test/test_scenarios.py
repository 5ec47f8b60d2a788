"""The bundled scenarios as installed: every file of scenarios/, every file a scenario names.

Data only, no cohab package imported (cohab_core reads the scenarios, its tests check their
content): what ``get_package_share_directory('cohab_scenarios')`` holds and what the ament
resource ``cohab_scenarios`` registers.
"""

from pathlib import Path

import pytest
import yaml
from ament_index_python.packages import get_package_share_directory
from ament_index_python.resources import get_resources

SOURCE = Path(__file__).resolve().parents[1] / 'scenarios'
SHARE = Path(get_package_share_directory('cohab_scenarios')) / 'scenarios'
SCENARIOS = sorted(p.parent.name for p in SOURCE.glob('*/scenario.yaml'))


def test_the_package_registers_its_scenarios() -> None:
    assert 'cohab_scenarios' in get_resources('cohab_scenarios')
    assert {'usar', 'usar2'} <= set(SCENARIOS)


def test_every_file_is_installed() -> None:
    files = sorted(str(p.relative_to(SOURCE)) for p in SOURCE.rglob('*') if p.is_file())
    installed = sorted(str(p.relative_to(SHARE)) for p in SHARE.rglob('*') if p.is_file())
    assert installed == files


@pytest.mark.parametrize('name', SCENARIOS)
def test_the_files_a_scenario_names_are_installed(name: str) -> None:
    data = yaml.safe_load((SHARE / name / 'scenario.yaml').read_text())
    agents = [*data['humans'], data.get('robot', {})]
    named = [data.get('domain'), *(a.get(k) for a in agents for k in ('domain', 'problem'))]
    named += [h.get('hypotheses', {}).get('file') for h in data['humans']]
    for relative in filter(None, named):
        assert (SHARE / name / relative).is_file(), f'{name}: {relative}'
