"""benchmarks/results/geo.json (tools/benchmark_geo.py --suite): its check case re-runs to the
recorded numbers, so a change of the geo stage that moves them fails here until the benchmark
is re-run; and the drift comparison catches a changed number."""
import copy
import json
from pathlib import Path

import pytest

from rzdg.benchmark.geo_suite import (BAR_F1, CONDITIONS, PIPELINES, SUITE_SEEDS, drifted,
                                      rerun_check)
from rzdg.benchmark.learning import TUNING_SEEDS

GEO_JSON = Path(__file__).resolve().parents[1] / 'benchmarks' / 'results' / 'geo.json'


@pytest.fixture(scope='module')
def stored():
    return json.loads(GEO_JSON.read_text())


def test_geo_json_covers_the_suite(stored):
    assert not set(stored['seeds']) & set(TUNING_SEEDS)
    assert len(stored['seeds']) >= 5 and tuple(stored['seeds']) == SUITE_SEEDS
    assert set(stored['conditions']) == set(CONDITIONS)
    for name, cond in stored['conditions'].items():
        assert set(cond['per_seed']) == {str(s) for s in stored['seeds']}, name
        assert set(cond['summary']) == set(PIPELINES), name
    assert stored['bar_f1'] == BAR_F1 and stored['commit'] and stored['machine']


def test_check_case_reproduces(stored):
    assert drifted(stored['check']['rows'], rerun_check(stored['check'])) == []


def test_drift_is_reported(stored):
    rows = stored['check']['rows']
    moved = copy.deepcopy(rows)
    name = next(iter(moved))
    moved[name]['f1'] += 0.01
    moved[name]['tp'] += 1
    assert drifted(rows, moved) == [f'{name}: f1 recorded {rows[name]["f1"]}, now '
                                    f'{moved[name]["f1"]}',
                                    f'{name}: tp recorded {rows[name]["tp"]}, now '
                                    f'{moved[name]["tp"]}']
    del moved[name]
    assert drifted(rows, moved)[0] == f'{name}: not computed'
