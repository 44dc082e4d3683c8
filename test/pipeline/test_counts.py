"""
Test :mod:`rot_convert.pipeline.counts`: what a conversion counts and how it is reported.

One :class:`Counts` serves the node's ``/diagnostics`` and the bag's summary: every reason
is counted, the totals add up, the keys keep their order, a period's worst level and
events start over at its end. The reports counted are the core's own.
"""

import math
from typing import Any, List, Tuple

from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st
import pytest
from rot_convert.core import convert_matrix
from rot_convert.core import convert_quaternion
from rot_convert.core.errors import MALFORMED
from rot_convert.core.errors import REASONS
from rot_convert.core.report import Level
from rot_convert.pipeline.counts import ALL_REASONS
from rot_convert.pipeline.counts import Counts

S = math.sqrt(0.5)

#: The keys of the bag's summary of a topic, in the order it prints them.
SUMMARY_KEYS = ['messages', 'orientations', 'converted', 'rejected', 'skipped', 'normalised',
                'projected', 'near_gimbal_lock', 'at_gimbal_lock', 'near_zero', 'near_pi']

#: Reports of the core: (name, report, the counts it adds, the period's event).
REPORTS: List[Tuple[str, Any, Tuple[str, ...], Any]] = [
    ('ok', convert_quaternion((math.cos(0.5), math.sin(0.5), 0.0, 0.0)).report, (), None),
    ('near zero', convert_quaternion((1.0, 0.0, 0.0, 0.0)).report, ('near_zero',), None),
    ('at gimbal lock', convert_quaternion((S, 0.0, S, 0.0)).report,
     ('near_gimbal_lock', 'at_gimbal_lock'), 'at gimbal lock'),
    ('near gimbal lock', convert_quaternion((math.cos(0.78), 0.0, math.sin(0.78), 0.0)).report,
     ('near_gimbal_lock',), 'near gimbal lock'),
    ('near pi', convert_quaternion((0.001, 1.0, 0.0, 0.0)).report, ('near_pi',),
     'axis-angle near pi'),
    ('normalised', convert_quaternion((0.9, 0.1, 0.2, 0.3)).report, ('normalised',),
     'quaternion normalised'),
    ('projected', convert_matrix(((1e-3, -1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0))).report,
     ('projected',), 'matrix projected'),
]

COUNTED = ('normalised', 'projected', 'near_gimbal_lock', 'at_gimbal_lock', 'near_zero',
           'near_pi')


def test_every_reason_has_a_count_from_the_start_in_the_order_reported() -> None:
    counts = Counts()
    assert list(counts.rejected) == list(ALL_REASONS) == list(REASONS) + ['too_large']
    assert set(counts.rejected.values()) == {0}
    assert counts.rejected_total == 0 and counts.worst == 0
    assert counts.end_period() == (0, {})
    summary = counts.as_dict()
    assert list(summary) == SUMMARY_KEYS
    assert summary['rejected'] == {}            # only the reasons seen


@pytest.mark.parametrize('reason', ALL_REASONS)
def test_a_rejection_is_counted_under_its_reason(reason: str) -> None:
    counts = Counts()
    counts.reject(reason)
    counts.reject(reason, 3)
    assert counts.rejected[reason] == 4
    assert counts.rejected_total == 4
    assert sum(n for r, n in counts.rejected.items() if r != reason) == 0
    assert counts.end_period() == (Level.ERROR, {f'rejected ({reason})': 2})
    summary = counts.as_dict()
    assert summary['rejected'] == {reason: 4}
    # A malformed message carries no orientation; every other rejection is one.
    assert summary['orientations'] == (0 if reason == MALFORMED else 4)
    assert summary['converted'] == 0


@pytest.mark.parametrize('name, report, adds, event', REPORTS, ids=[r[0] for r in REPORTS])
def test_a_report_is_counted_by_what_it_says(name: str, report: Any, adds: Tuple[str, ...],
                                             event: Any) -> None:
    for field in adds:
        assert getattr(report, field), (name, field)     # the core says so
    counts = Counts()
    counts.record(report)
    counts.record(report)
    assert counts.converted == 2
    assert {f: getattr(counts, f) for f in COUNTED} == {f: 2 if f in adds else 0
                                                        for f in COUNTED}
    worst, events = counts.end_period()
    assert worst == report.level
    assert events == ({event: 2} if event else {})
    assert counts.rejected_total == 0


def test_the_worst_of_a_period_is_kept_and_starts_over() -> None:
    counts = Counts()
    by_name = {r[0]: r[1] for r in REPORTS}
    counts.record(by_name['at gimbal lock'])
    counts.reject('shape')
    counts.record(by_name['ok'])
    counts.record(by_name['normalised'])
    worst, events = counts.end_period()
    assert worst == Level.ERROR
    assert list(events) == ['at gimbal lock', 'rejected (shape)', 'quaternion normalised']
    counts.record(by_name['near pi'])
    assert counts.end_period() == (Level.WARN, {'axis-angle near pi': 1})
    assert counts.end_period() == (0, {})
    assert (counts.converted, counts.rejected_total) == (4, 1)      # totals stay


def test_the_summary_lists_rejections_in_reason_order_then_others() -> None:
    counts = Counts()
    for reason in ('too_large', 'malformed', 'zzz_new', 'shape', 'aaa_new'):
        counts.reject(reason)
    assert list(counts.as_dict()['rejected']) == [
        'shape', 'malformed', 'too_large', 'aaa_new', 'zzz_new']


def test_add_sums_the_counts_of_child_frames() -> None:
    total, child = Counts(), Counts()
    by_name = {r[0]: r[1] for r in REPORTS}
    total.record(by_name['at gimbal lock'])
    total.reject('shape')
    child.record(by_name['at gimbal lock'])
    child.record(by_name['projected'])
    child.skipped_no_orientation = 2
    child.reject('shape', 2)
    child.reject('non_finite')
    total.add(child)
    assert total.converted == 3
    assert (total.at_gimbal_lock, total.near_gimbal_lock, total.projected) == (2, 2, 1)
    assert total.skipped_no_orientation == 2
    assert total.rejected['shape'] == 3 and total.rejected['non_finite'] == 1
    assert total.rejected_total == 4
    assert child.converted == 2 and child.rejected_total == 3        # the child unchanged


def test_diagnostics_report_every_count_and_the_period() -> None:
    diagnostics = pytest.importorskip('rot_convert.node.diagnostics')
    counters = diagnostics.ConversionCounters()
    status = diagnostics.TaskStatus('/n: conversion')
    counters.fill(status, None)
    assert (status.level, status.message) == (0, 'waiting for input')
    by_name = {r[0]: r[1] for r in REPORTS}
    counters.received = 4
    counters.record(by_name['at gimbal lock'])
    counters.record(by_name['ok'])
    counters.reject('zero_norm')
    counters.reject('zero_norm')
    status = diagnostics.TaskStatus('/n: conversion')
    counters.fill(status, 2.0)
    assert status.level == Level.ERROR
    assert status.message == 'at gimbal lock: 1, rejected (zero_norm): 2'
    values = [(kv.key, kv.value) for kv in status.values]
    keys = [k for k, _ in values]
    assert keys[:3] == ['received', 'converted', 'rejected']
    assert keys[3:3 + len(ALL_REASONS)] == [f'rejected {r}' for r in ALL_REASONS]
    found = dict(values)
    assert (found['received'], found['converted'], found['rejected']) == ('4', '2', '2')
    assert found['rejected zero_norm'] == '2' and found['rejected shape'] == '0'
    assert (found['near gimbal lock'], found['at gimbal lock']) == ('1', '1')
    assert found['input rate (Hz)'] == '2.000'
    status = diagnostics.TaskStatus('/n: conversion')
    counters.fill(status, 2.0)                  # a new period: nothing happened in it
    assert (status.level, status.message) == (0, 'converting')
    assert {kv.key: kv.value for kv in status.values}['rejected'] == '2'


operations = st.lists(st.one_of(st.sampled_from(ALL_REASONS),
                                st.sampled_from(range(len(REPORTS)))), max_size=40)


@settings(max_examples=100, deadline=None)
@given(operations)
def test_the_totals_add_up(ops: List[Any]) -> None:
    counts = Counts()
    for op in ops:
        if isinstance(op, str):
            counts.reject(op)
        else:
            counts.record(REPORTS[op][1])
    rejected = [op for op in ops if isinstance(op, str)]
    assert counts.rejected_total == len(rejected)
    assert counts.converted == len(ops) - len(rejected)
    summary = counts.as_dict()
    assert summary['orientations'] == len(ops) - rejected.count(MALFORMED)
    assert sum(summary['rejected'].values()) == len(rejected)
    assert counts.near_gimbal_lock >= counts.at_gimbal_lock
    worst, events = counts.end_period()
    levels = [REPORTS[op][1].level for op in ops if not isinstance(op, str)]
    assert worst == (Level.ERROR if rejected else max([0] + [int(v) for v in levels]))
    assert sum(n for what, n in events.items() if what.startswith('rejected')) == len(
        rejected)
