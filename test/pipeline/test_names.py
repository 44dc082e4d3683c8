"""
Test :mod:`rot_convert.pipeline.names`: the status names a converter gives and a monitor reads.

A name built by :func:`status_name` reads back as what it names, for every kind, with and
without an input, fully qualified or bare; a name of another tool's status reads as None,
so a monitor never mistakes it for a converter's.
"""

from typing import Optional

from hypothesis import given
from hypothesis import strategies as st
import pytest
from rot_convert.pipeline.names import CONVERSION
from rot_convert.pipeline.names import DEFAULT_NODE
from rot_convert.pipeline.names import KINDS
from rot_convert.pipeline.names import NODE_SETTING_KEYS
from rot_convert.pipeline.names import parse_status_name
from rot_convert.pipeline.names import SETTING_KEYS
from rot_convert.pipeline.names import SINGULARITY
from rot_convert.pipeline.names import status_name
from rot_convert.pipeline.names import StatusName
from rot_convert.pipeline.names import SUMMARY

#: ROS name tokens: letters, digits and underscores, not starting with a digit.
tokens = st.from_regex(r'[A-Za-z_][A-Za-z0-9_]{0,12}', fullmatch=True)
nodes = st.one_of(tokens, st.lists(tokens, min_size=1, max_size=4).map(
    lambda parts: '/' + '/'.join(parts)))


@pytest.mark.parametrize('node, kind, input_name, name', [
    ('/rot_convert', CONVERSION, None, '/rot_convert: conversion'),
    ('/robot/conv', CONVERSION, 'imu', '/robot/conv: imu conversion'),
    ('/several', SUMMARY, None, '/several: summary'),
    ('/several', SINGULARITY, 'a', '/several: a singularity'),
    ('rot_convert', CONVERSION, '', 'rot_convert: conversion')])
def test_names_are_node_colon_input_kind(node: str, kind: str, input_name: Optional[str],
                                         name: str) -> None:
    assert status_name(node, kind, input_name) == name
    assert parse_status_name(name) == StatusName(node, input_name or '', kind)


@given(node=nodes, kind=st.sampled_from(KINDS), input_name=st.one_of(st.none(), tokens))
def test_every_name_reads_back_as_what_it_names(node: str, kind: str,
                                                input_name: Optional[str]) -> None:
    parsed = parse_status_name(status_name(node, kind, input_name))
    assert parsed == StatusName(node, input_name or '', kind)


@pytest.mark.parametrize('name', [
    'rot_convert', '/rot_convert conversion', ': conversion', '/n: ', '/n: conversions',
    '/n: a b conversion', '/n:  conversion', '/n: a  conversion',
    'camera_driver: Frequency Status', '/n: a conversion extra'])
def test_another_status_is_not_a_converters(name: str) -> None:
    assert parse_status_name(name) is None


def test_the_default_node_and_the_keys() -> None:
    assert DEFAULT_NODE == '/rot_convert'
    assert status_name(DEFAULT_NODE, SINGULARITY) == '/rot_convert: singularity'
    assert set(KINDS) == {CONVERSION, SUMMARY, SINGULARITY}
    assert len(set(SETTING_KEYS + NODE_SETTING_KEYS)) == len(SETTING_KEYS) + 1
    assert SETTING_KEYS[:2] == ('input type', 'input topic')
