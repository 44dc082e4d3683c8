"""Test the PNGs of ``rot-convert bag --plot``: the figure's data, and the files read back."""

import json
import math
from pathlib import Path
import time
from typing import Any

import numpy as np
import pytest
from rot_convert.cli.bag import plot
from rot_convert.core.report import DEFAULT_THRESHOLDS
from rot_convert.core.report import make_report
from support.bag import run_bag
from support.bag import sample_messages
from support.bag import write_bag


def test_one_png_per_converted_stream_read_back(tmp_path: Path) -> None:
    samples = sample_messages()
    bag = write_bag(tmp_path / 'in', samples)
    status, out, err = run_bag(bag, tmp_path / 'out', '--plot', tmp_path / 'plots', '--json',
                               '--degrees', '--topic', '/quat', '--topic', '/tf',
                               '--topic', '/markers', '--topic', '/empty')
    assert status == 1, err
    names = sorted(p.name for p in (tmp_path / 'plots').iterdir())
    assert names == ['_empty.png', '_markers.png', '_quat.png', '_tf_arm_link_1.png',
                     '_tf_base_link.png', '_tf_camera.png']
    import matplotlib.image
    for name in names:
        image = matplotlib.image.imread(tmp_path / 'plots' / name)
        assert image.shape[:2] == (750, 1200)
        assert float(image[..., :3].std()) > 0.05, name
    assert json.loads(out)['topics']['/quat']['at_gimbal_lock'] >= 1


def report(margin: float, locked: bool, angle: float) -> Any:
    return make_report('xyz', margin, locked, angle, DEFAULT_THRESHOLDS)


def test_figure_data_keeps_extremes_spans_and_rejects() -> None:
    data = plot.PlotData('/imu', 'imu', 0, 10 ** 9, 'deg', 'xyz', 'Euler xyz in deg',
                         bins=100)
    for k in range(1000):
        t = k * 10 ** 6
        spike = 170.0 if k == 503 else 0.0
        locked = 600 <= k < 605
        data.add(t, (k * 0.1, spike, -k * 0.1), 0.5,
                 report(0.0 if locked else 1.0, locked, 0.5))
    data.reject(200 * 10 ** 6)
    fig = plot.figure(data)
    euler_ax, angle_ax = fig.axes
    lines = euler_ax.get_lines()[:3]
    assert [line.get_label() for line in lines] == ['roll (x)', 'pitch (y)', 'yaw (z)']
    assert max(lines[1].get_ydata()) == 170.0            # a single spike survives
    assert max(lines[0].get_ydata()) == pytest.approx(99.9)
    assert len(lines[0].get_xdata()) <= 200
    assert 'xyz' in fig.get_suptitle() and '/imu' in fig.get_suptitle()
    assert euler_ax.get_ylabel() == 'Euler angles xyz [deg]'
    assert angle_ax.get_xlabel().endswith('[s]') and '[deg]' in angle_ax.get_ylabel()
    assert data.spans(data.at) and data.at_total == 5 and data.near_total == 5
    (x0, x1), = data.spans(data.at)
    assert x0 <= 0.6 <= x1 + 0.01
    crosses = [line for line in angle_ax.get_lines() if line.get_marker() == 'x']
    assert crosses and crosses[0].get_xdata()[0] == pytest.approx(0.2, abs=0.01)
    angle_values = angle_ax.get_lines()[0].get_ydata()
    assert set(np.round(angle_values, 9)) == {round(math.degrees(0.5), 9)}


def test_a_million_samples_draw_in_under_ten_seconds(tmp_path: Path) -> None:
    data = plot.PlotData('/imu', 'imu', 0, 10 ** 10, 'rad', 'xyz', 'Euler xyz in rad')
    ok = report(1.0, False, 1.0)
    add = data.add
    start = time.perf_counter()
    for k in range(10 ** 6):
        add(k * 10 ** 4, (math.sin(k * 1e-4), 0.1, -0.1), 1.0, ok)
    gather = time.perf_counter() - start
    start = time.perf_counter()
    plot.save(data, tmp_path / 'big.png')
    draw = time.perf_counter() - start
    assert (tmp_path / 'big.png').stat().st_size > 10000
    assert draw < 10.0, (gather, draw)


def _spans(ax: Any, colour: str) -> list:
    """Return (x0, x1, middle) of the spans of ``colour`` on ``ax``: axes units, then data."""
    import matplotlib.colors
    rgb = matplotlib.colors.to_rgb(colour)
    spans = []
    for patch in ax.patches:
        if matplotlib.colors.to_rgb(patch.get_facecolor()) != rgb:
            continue
        corners = patch.get_path().transformed(patch.get_patch_transform()).vertices
        xs = ax.transAxes.inverted().transform(ax.transData.transform(
            np.column_stack([corners[:, 0], np.zeros(len(corners))])))[:, 0]
        middle = (corners[:, 0].min() + corners[:, 0].max()) / 2
        spans.append((float(xs.min()), float(xs.max()), float(middle)))
    return sorted(spans)


def test_one_flagged_sample_a_second_is_drawn_visible() -> None:
    # A 1 Hz stream in a 30-minute bag: every flagged sample is alone in its bin.
    data = plot.PlotData('/markers', 'pose_array', 0, 1800 * 10 ** 9, 'deg', 'xyz',
                         'Euler xyz in deg')
    near_at = {100: False, 700: False, 701: False, 1500: True}
    for k in range(1801):
        locked = near_at.get(k)
        margin = 0.0 if locked else (0.005 if locked is not None else 1.0)
        data.add(k * 10 ** 9, (0.0, 0.0, 0.0), 0.5, report(margin, bool(locked), 0.5))
    fig = plot.figure(data)
    euler_ax, angle_ax = fig.axes
    for ax in (euler_ax, angle_ax):
        near = _spans(ax, 'orange')
        at = _spans(ax, 'red')
        # Three runs near lock (700 and 701 are one), one at lock; each MIN_SPAN wide at least.
        assert len(near) == 3 and len(at) == 1, (near, at)
        # (axes units: the data range is the time axis less matplotlib's 5% margins)
        assert all(x1 - x0 >= plot.MIN_SPAN / 1.1 for x0, x1, _ in near + at), (near, at)
        assert all(x1 - x0 < 0.02 for x0, x1, _ in near + at)
        # (each middle within a bin or two, 0.9 s each, of its samples')
        assert [middle for _, _, middle in near] == pytest.approx([100, 700.5, 1500], abs=1)
        assert at[0][2] == pytest.approx(1500, abs=1)
    labels = [text.get_text() for text in euler_ax.get_legend().get_texts()]
    assert 'near gimbal lock (4, at included)' in labels
    assert 'at gimbal lock (1)' in labels
    assert '4 near gimbal lock (1 of them at)' in fig.get_suptitle()


def test_widened_spans_merge_instead_of_overlapping() -> None:
    data = plot.PlotData('/imu', 'imu', 0, 10 ** 9, 'rad', 'xyz', 'Euler xyz in rad',
                         bins=1000)
    flags = [False] * 1000
    for i in (10, 12, 500, 501, 502):
        flags[i] = True
    runs = data.spans(flags, 0.008)
    assert len(runs) == 2
    assert runs[0][0] < 0.011 < 0.0125 < runs[0][1]
    assert all(b[0] > a[1] for a, b in zip(runs, runs[1:]))
    narrow = data.spans(flags)
    assert len(narrow) == 3
    assert [x1 - x0 for x0, x1 in narrow] == pytest.approx([0.001, 0.001, 0.003], rel=0.01)
