"""
Draw what happened to one converted stream: Euler angles and rotation angle over time.

:class:`PlotData` gathers while the bag is converted, in bounded memory: the time span of
the bag is cut into :data:`BINS` bins and each bin keeps the lowest and highest value of
every angle, whether it saw an orientation near or at gimbal lock, and how many were
rejected. That is a decimation for drawing only (every number of the bag, the CSV and the
summary is computed from every message) and it keeps extremes: a single spike still shows.

:func:`figure` draws it with matplotlib's Agg backend (imported only there): the Euler
angles in the chosen unit on top, the rotation angle below with pi marked, spans near
gimbal lock shaded orange and at gimbal lock red (each at least :data:`MIN_SPAN` of the time
axis wide, so that one sample shows at any rate), rejected samples as red crosses, the
convention in the title.
"""

import math
from pathlib import Path
from typing import Any, List, Optional, Sequence, Tuple

#: Bins across the time span of the bag.
BINS = 2000
#: The narrowest shaded span, as a fraction of the time axis: a few pixels of a 12-inch figure.
MIN_SPAN = 0.004

_INF = math.inf


def euler_names(sequence: str) -> List[str]:
    """Return the labels of the three Euler angles of ``sequence``."""
    if sequence == 'xyz':
        return ['roll (x)', 'pitch (y)', 'yaw (z)']
    kind = 'moving' if sequence.isupper() else 'fixed'
    return [f'{ordinal} about {kind} {axis.lower()}'
            for ordinal, axis in zip(('1st', '2nd', '3rd'), sequence)]


class PlotData:
    """
    The binned series of one stream.

    :param name: the stream's topic prefix, for the title.
    :param input_type: how it was read, for the title.
    :param start: log time (ns) of the first message of the bag.
    :param end: log time (ns) of the last message of the bag.
    :param unit: ``rad`` or ``deg``, the unit of the Euler angles passed to :meth:`add`.
    :param convention: the settings in words, for the title.
    """

    def __init__(self, name: str, input_type: str, start: int, end: int, unit: str,
                 sequence: str, convention: str, bins: int = BINS) -> None:
        self.name = name
        self.input_type = input_type
        self.start = start
        self.unit = unit
        self.sequence = sequence
        self.convention = convention
        self.bins = bins
        self._scale = (bins - 1) / (end - start) if end > start else 0.0
        self.low = [[_INF] * bins for _ in range(4)]       # 3 Euler angles, then theta
        self.high = [[-_INF] * bins for _ in range(4)]
        self.near = [False] * bins
        self.at = [False] * bins
        self.rejected = [0] * bins
        self.samples = 0
        self.rejected_total = 0
        self.near_total = 0
        self.at_total = 0
        self._angle_scale = 180.0 / math.pi if unit == 'deg' else 1.0

    def _bin(self, t: int) -> int:
        i = int((t - self.start) * self._scale)
        return 0 if i < 0 else (self.bins - 1 if i >= self.bins else i)

    def add(self, t: int, euler: Sequence[float], angle: float, report: Any) -> None:
        """Add one converted orientation: Euler angles in the unit, angle in radians."""
        i = self._bin(t)
        self.samples += 1
        low, high = self.low, self.high
        values = (euler[0], euler[1], euler[2], angle * self._angle_scale)
        for k in range(4):
            v = values[k]
            if v < low[k][i]:
                low[k][i] = v
            if v > high[k][i]:
                high[k][i] = v
        if report.near_gimbal_lock:
            self.near[i] = True
            self.near_total += 1
            if report.at_gimbal_lock:
                self.at[i] = True
                self.at_total += 1

    def add_array(self, t: int, euler: Any, conversion: Any, counts: Any) -> None:
        """Add the converted orientations of one PoseArray (numpy arrays, rejected rows NaN)."""
        import numpy as np

        i = self._bin(t)
        valid = conversion.valid
        rejected = int(np.count_nonzero(~valid))
        if rejected:
            self.rejected[i] += rejected
            self.rejected_total += rejected
        if not valid.any():
            return
        self.samples += int(np.count_nonzero(valid))
        columns = list(euler[valid].T) + [conversion.angle[valid] * self._angle_scale]
        for k, column in enumerate(columns):
            self.low[k][i] = min(self.low[k][i], float(column.min()))
            self.high[k][i] = max(self.high[k][i], float(column.max()))
        locked = conversion.at_gimbal_lock[valid]
        near = locked | (conversion.gimbal_margin[valid]
                         < conversion.thresholds.gimbal_warn_margin)
        if near.any():
            self.near[i] = True
            self.near_total += int(np.count_nonzero(near))
            if locked.any():
                self.at[i] = True
                self.at_total += int(np.count_nonzero(locked))

    def reject(self, t: int) -> None:
        """Add one rejected sample."""
        self.rejected[self._bin(t)] += 1
        self.rejected_total += 1

    def seconds(self, i: int) -> float:
        """Return the time of the middle of bin ``i``, in seconds since the start."""
        if not self._scale:
            return 0.0
        return (i + 0.5) / self._scale * 1e-9

    def series(self, k: int) -> Tuple[List[float], List[float]]:
        """Return (times, values) of series ``k`` (0-2 Euler, 3 angle): each bin's extremes."""
        times: List[float] = []
        values: List[float] = []
        low, high = self.low[k], self.high[k]
        for i in range(self.bins):
            if low[i] <= high[i]:
                x = self.seconds(i)
                times.append(x)
                values.append(low[i])
                if high[i] != low[i]:
                    times.append(x)
                    values.append(high[i])
        return times, values

    def duration(self) -> float:
        """Return the seconds that the bins cover (1.0 for a bag of one instant)."""
        return self.bins / self._scale * 1e-9 if self._scale else 1.0

    def spans(self, flags: Sequence[bool], min_width: float = 0.0) -> List[Tuple[float, float]]:
        """
        Return the (start, end) seconds of each run of flagged bins.

        A run is one bin wide per bin, and at least ``min_width`` seconds (centred on it),
        so that one flagged sample shows whatever the rate; runs that the widening makes
        overlap are merged, so that no time is shaded twice.
        """
        bin_width = self.duration() / self.bins
        runs: List[Tuple[float, float]] = []
        i = 0
        while i < self.bins:
            if not flags[i]:
                i += 1
                continue
            j = i
            while j + 1 < self.bins and flags[j + 1]:
                j += 1
            x0, x1 = self.seconds(i) - bin_width / 2, self.seconds(j) + bin_width / 2
            if x1 - x0 < min_width:
                middle = (x0 + x1) / 2
                x0, x1 = middle - min_width / 2, middle + min_width / 2
            if runs and x0 <= runs[-1][1]:
                x0 = runs.pop()[0]
            runs.append((x0, x1))
            i = j + 1
        return runs

    def rejected_times(self) -> List[float]:
        """Return the times of the bins that hold a rejected sample."""
        return [self.seconds(i) for i in range(self.bins) if self.rejected[i]]


def figure(data: PlotData) -> Any:
    """Return the matplotlib Figure (Agg) of ``data``; nothing is drawn on screen."""
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    unit = data.unit
    fig = Figure(figsize=(12, 7.5), dpi=100, layout='constrained')
    euler_ax, angle_ax = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    colours = ('tab:blue', 'tab:green', 'tab:purple')
    for k, (label, colour) in enumerate(zip(euler_names(data.sequence), colours)):
        times, values = data.series(k)
        euler_ax.plot(times, values, '.', markersize=2.5, color=colour, label=label)
    times, values = data.series(3)
    angle_ax.plot(times, values, '.', markersize=2.5, color='black',
                  label='rotation angle \N{GREEK SMALL LETTER THETA}')
    pi = 180.0 if unit == 'deg' else math.pi
    angle_ax.axhline(pi, color='tab:red', linestyle='--', linewidth=1,
                     label='\N{GREEK SMALL LETTER THETA} = \N{GREEK SMALL LETTER PI}: '
                           'axis sign ambiguous')
    angle_ax.set_ylim(-0.03 * pi, 1.08 * pi)
    handles = []
    # Every flagged bin is shaded at least MIN_SPAN of the time axis wide, so that a single
    # message shows at any rate. "Near" counts the samples at lock too (as the summary and
    # the report's near_gimbal_lock do); the red spans of those are drawn over the orange.
    min_width = MIN_SPAN * data.duration()
    for flags, colour, alpha, label in (
            (data.near, 'orange', 0.35, f'near gimbal lock ({data.near_total}, at included)'),
            (data.at, 'red', 0.5, f'at gimbal lock ({data.at_total})')):
        runs = data.spans(flags, min_width)
        for ax in (euler_ax, angle_ax):
            for x0, x1 in runs:
                ax.axvspan(x0, x1, color=colour, alpha=alpha, linewidth=0)
        if runs:
            handles.append(Patch(color=colour, alpha=alpha, label=label))
    rejected = data.rejected_times()
    if rejected:
        for ax in (euler_ax, angle_ax):
            ax.plot(rejected, [0.04] * len(rejected), 'x', color='red', markersize=7,
                    markeredgewidth=1.5, transform=ax.get_xaxis_transform(),
                    label=f'rejected ({data.rejected_total})' if ax is angle_ax else None)
    unit_label = 'deg' if unit == 'deg' else 'rad'
    euler_ax.set_ylabel(f'Euler angles {data.sequence} [{unit_label}]')
    angle_ax.set_ylabel(f'rotation angle \N{GREEK SMALL LETTER THETA} [{unit_label}]')
    angle_ax.set_xlabel('time since the first message of the bag [s]')
    euler_ax.legend(handles=euler_ax.get_legend_handles_labels()[0] + handles,
                    loc='upper right', fontsize='small', markerscale=4, framealpha=0.8)
    angle_handles, _ = angle_ax.get_legend_handles_labels()
    angle_handles[0] = Line2D([], [], linestyle='', marker='.', markersize=10, color='black',
                              label=angle_handles[0].get_label())
    angle_ax.legend(handles=angle_handles, loc='upper right', fontsize='small',
                    framealpha=0.8)
    for ax in (euler_ax, angle_ax):
        ax.grid(True, alpha=0.3)
    if not data.samples and not data.rejected_total:
        euler_ax.text(0.5, 0.5, 'no orientation in this topic', ha='center',
                      transform=euler_ax.transAxes)
    fig.suptitle(f'{data.name} ({data.input_type}): {data.convention}\n'
                 f'{data.samples} converted, {data.rejected_total} rejected, '
                 f'{data.near_total} near gimbal lock ({data.at_total} of them at); '
                 'each bin shows its lowest and highest value')
    return fig


def save(data: PlotData, path: Path, fig: Optional[Any] = None) -> Path:
    """Draw ``data`` (or save ``fig``, its figure) as a PNG at ``path``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = fig if fig is not None else figure(data)
    FigureCanvasAgg(fig)
    fig.savefig(path, format='png')
    return path
