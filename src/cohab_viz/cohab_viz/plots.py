"""Episode and recognition figures as PNG files (matplotlib's Agg canvas; no pyplot, no ROS).

Two figures, each a PNG exactly ``width_px`` wide (the height grows with the rows):

- ``episode_figure(record, path)``: the timeline of one closed-loop episode (``sim --plot``)
  from an ``EpisodeRecord``: one row per agent with its action per step (failed actions
  hatched red and marked ✗, the step its goal was reached starred), under each human's row
  one heat strip per resource with his predicted usage G^λ(t) (section 2.3) as it stood when
  step t ran (framed where he actually used it: held before or after step t, the profiles'
  convention), a row per resource with its holder after each step, actual conflicts as red
  vertical lines, re-plans as triangles above the rows (dotted vertical lines where the plan
  changed).
- ``recognition_figure(goals, profiles, path)``: the goal posterior as horizontal bars and the
  profiles (usage per resource, fluent profiles that are not all zero) as heat strips over the
  steps from the origin (``recognize --plot``).

matplotlib is imported inside the functions: importing this module costs nothing and needs no
display. Only plain data and ``cohab_core`` types come in.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cohab_core.errors import CohabError
from cohab_core.profile import ProfileKind, ProfileSet
from cohab_core.textfile import check_path
from cohab_core.world_step import ActionOutcome, Conflict

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

DPI = 100
"""Pixels per inch of the PNGs: sizes below are in pixels."""
DEFAULT_WIDTH = 1600
MIN_WIDTH = 400
HEAT_CMAP = 'Reds'
FAILED = '#d62728'
CONFLICT = '#d62728'
REPLAN_CHANGED = '#1f4e9c'
REPLAN_SAME = '#a3adbf'
IDLE = '#f0f0f0'
CHAR_PX = 6.3
"""Approximate width of a character of the 8 pt labels, in pixels."""

# Short verbs of the bundled USAR domain's actions; any other action shows its first word.
VERBS = {'pick_up_medkit': 'pick', 'drop_off': 'drop', 'conduct_triage': 'triage'}


# -- the episode record -----------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Replan:
    """A robot plan after the first one, made for ``step`` (received after step - 1 ran)."""

    step: int
    solve_time: float = 0.0
    changed: bool = True
    """Whether it differs from the previous plan on the steps both cover."""
    status: str = 'OPTIMAL'


@dataclass(frozen=True)
class EpisodeRecord:
    """What ``episode_figure`` draws: one simulated episode, step by step.

    Every per-step sequence has one entry per element of ``steps`` (absolute world steps,
    ascending). ``actions`` maps each agent, in row order, to its ActionOutcome per step (None:
    not reported); ``holders`` each resource to its holder after each step ('' = nobody);
    ``usage`` maps (human, resource) to his usage probability for each step from the latest
    profiles published before that step ran (None: no profiles yet). ``goals_reached``: the
    first step each agent's goal held.
    """

    steps: tuple[int, ...]
    actions: Mapping[str, Sequence[ActionOutcome | None]]
    holders: Mapping[str, Sequence[str]] = field(default_factory=dict)
    conflicts: tuple[Conflict, ...] = ()
    replans: tuple[Replan, ...] = ()
    usage: Mapping[tuple[str, str], Sequence[float | None]] = field(default_factory=dict)
    goals_reached: Mapping[str, int] = field(default_factory=dict)
    title: str = ''

    def __post_init__(self) -> None:
        object.__setattr__(self, 'steps', tuple(int(s) for s in self.steps))
        n = len(self.steps)
        if list(self.steps) != sorted(set(self.steps)):
            raise ValueError(f'episode record: steps {list(self.steps)} are not ascending')
        for what, table in (('actions', self.actions), ('holders', self.holders),
                            ('usage', self.usage)):
            for key, values in table.items():
                if len(values) != n:
                    raise ValueError(f'episode record: {what} of {key!r} has {len(values)} '
                                     f'entries for {n} steps')
        for key, values in self.usage.items():
            for v in values:
                if v is not None and (math.isnan(v) or not 0.0 <= v <= 1.0):
                    raise ValueError(f'episode record: usage of {key!r}: {v!r} not in [0, 1]')

    @property
    def agents(self) -> list[str]:
        """The rows: agents with actions, then humans with usage only."""
        rows = list(self.actions)
        rows += [h for h, _ in self.usage if h not in rows]
        return list(dict.fromkeys(rows))


# -- small helpers ----------------------------------------------------------------------------
def plot_path_problem(path: str | os.PathLike[str]) -> str | None:
    """Why a PNG cannot be written at ``path``, or None.

    No file can have that name (a NUL byte, too long), its folder is missing or not writable.
    """
    try:
        target = check_path(path, 'figure')
    except CohabError as err:
        return str(err)
    folder = target.parent if str(target.parent) else Path('.')
    if target.is_dir():
        return f'{target} is a folder'
    if not folder.is_dir():
        return f'no such folder: {folder}'
    if not os.access(folder, os.W_OK | os.X_OK):
        return f'folder not writable: {folder}'
    if target.exists() and not os.access(target, os.W_OK):
        return f'file not writable: {target}'
    return None


def short_label(action: ActionOutcome, agent: str = '', resources: Sequence[str] = ()) -> str:
    """A few characters for a timeline cell: ``→hall5``, ``pick mk1``, ``triage room1``.

    The agent's own name is left out; a move shows its destination; an action on a resource
    shows the resource, any other its last argument; idle is ''. Failed actions start with ✗.
    """
    if action.noop:
        return ''
    args = [a for a in action.args if a != agent]
    name = action.action.lower()
    if name.startswith('move') or name.startswith('go'):
        text = '→' + args[-1] if args else name
    else:
        verb = VERBS.get(name, name.split('_')[0])
        shown = [a for a in args if a in resources] or args[-1:]
        text = ' '.join([verb, *shown])
    return ('✗ ' if not action.succeeded else '') + text


def _fit(text: str, px: float, char_px: float = CHAR_PX) -> str:
    """Text shortened (with …) to about ``px`` pixels; '' if not even two characters fit."""
    chars = int(px / char_px)
    if len(text) <= chars:
        return text
    return text[:chars - 1] + '…' if chars >= 2 else ''


def _value_text(v: float) -> str:
    """0.83 -> '.83', 1 -> '1', 0.004 -> '' (zero cells stay blank)."""
    if v < 0.005:
        return ''
    return '1' if v >= 0.995 else f'{v:.2f}'[1:]


def _spans(values: Sequence[Any]) -> list[tuple[int, int, Any]]:
    """Runs of equal values: (first index, last index, value)."""
    out: list[tuple[int, int, Any]] = []
    for i, v in enumerate(values):
        if out and out[-1][2] == v:
            out[-1] = (out[-1][0], i, v)
        else:
            out.append((i, i, v))
    return out


def _new_figure(width_px: int, height_px: float) -> Figure:
    """A Figure of exactly width_px x ceil(height_px) pixels on an Agg canvas."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if width_px < MIN_WIDTH:
        raise ValueError(f'width {width_px} px: at least {MIN_WIDTH} px')
    # A quarter pixel more than asked: Agg truncates the size to whole pixels.
    fig = Figure(figsize=((width_px + 0.25) / DPI, (math.ceil(height_px) + 0.25) / DPI),
                 dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path: str | os.PathLike[str]) -> Path:
    target = Path(path)
    fig.savefig(target, dpi=DPI, format='png')
    return target


def _axes(fig: Figure, left: float, top: float, width: float, height: float) -> Axes:
    """Axes placed in pixels from the figure's top-left corner."""
    fw, fh = fig.bbox.width, fig.bbox.height
    return fig.add_axes((left / fw, 1 - (top + height) / fh, width / fw, height / fh))


def _heat_cells(ax: Axes, xs: Sequence[float], values: Sequence[float | None], y: float,
                height: float, show_values: bool, fontsize: float) -> None:
    """One heat strip: a cell per x coloured by its value (None: light grey, hatched)."""
    from matplotlib import colormaps
    from matplotlib.patches import Rectangle

    cmap = colormaps[HEAT_CMAP]
    for x, v in zip(xs, values, strict=True):
        if v is None:
            ax.add_artist(Rectangle((x - 0.5, y), 1, height, facecolor='#fafafa',
                                   edgecolor='#d8d8d8', hatch='....', linewidth=0))
            continue
        ax.add_artist(Rectangle((x - 0.5, y), 1, height, facecolor=cmap(v),
                               edgecolor='white', linewidth=0.4))
        text = _value_text(v) if show_values else ''
        if text:
            ax.text(x, y + height / 2, text, ha='center', va='center', fontsize=fontsize,
                    color='white' if v > 0.6 else '#333333')


def _colorbar(fig: Figure, left: float, top: float, width: float, label: str) -> None:
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    cax = _axes(fig, left, top, width, 12)
    bar = fig.colorbar(ScalarMappable(Normalize(0, 1), colormaps[HEAT_CMAP]), cax=cax,
                       orientation='horizontal')
    bar.set_label(label, fontsize=8, labelpad=2)
    bar.ax.tick_params(labelsize=7)


def _row_label(ax: Axes, y: float, text: str, size: float = 9, weight: str = 'normal',
               colour: str = 'black') -> None:
    """A label left of the axes at data height y."""
    ax.text(-0.006, y, text, transform=ax.get_yaxis_transform(), ha='right', va='center',
            fontsize=size, fontweight=weight, color=colour)


def _step_axis(ax: Axes, xs: Sequence[int], plot_px: float, label: str) -> None:
    from matplotlib.ticker import MaxNLocator, MultipleLocator

    ax.set_xlim(xs[0] - 0.5, xs[-1] + 0.5)
    if plot_px / max(1, len(xs)) >= 16:
        ax.xaxis.set_major_locator(MultipleLocator(1))
    else:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True, nbins=30))
    ax.tick_params(axis='x', labelsize=8, length=3)
    ax.set_yticks([])
    ax.set_xlabel(label, fontsize=9, labelpad=2)
    for side in ('top', 'right', 'left'):
        ax.spines[side].set_visible(False)


# -- the episode figure -----------------------------------------------------------------------
_PALETTE = ('#aec7e8', '#ffbb78', '#98df8a', '#c5b0d5', '#c49c94', '#f7b6d2', '#dbdb8d',
            '#9edae5', '#d9d9d9')
_AGENT_COLOURS = ('#1f77b4', '#2ca02c', '#9467bd', '#8c564b', '#e377c2', '#17becf', '#bcbd22',
                  '#ff7f0e')


def episode_figure(record: EpisodeRecord, path: str | os.PathLike[str],
                   width_px: int = DEFAULT_WIDTH) -> Path:
    """Draw the timeline of ``record`` into the PNG ``path``, ``width_px`` wide; the path.

    Rows from the top: re-plans (▼ at the boundary before the step they were made for; dark:
    the plan changed, light: the same plan again) and conflicts; per agent its actions and,
    for a human, one usage strip per resource; one holder row per resource. ValueError for a
    record without steps.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Rectangle

    if not record.steps:
        raise ValueError('episode record without steps')
    steps = list(record.steps)
    n = len(steps)
    resources = sorted(record.holders) or sorted({r for _, r in record.usage})
    agents = record.agents
    humans_usage = {a: [r for (h, r) in record.usage if h == a] for a in agents}
    labels = {a: [short_label(x, a, resources) if x is not None else ''
                  for x in record.actions.get(a, [None] * n)] for a in agents}

    left = 190.0
    right = 24.0
    plot_w = width_px - left - right
    px_step = plot_w / n
    longest = max((len(t) for ts in labels.values() for t in ts), default=4)
    horizontal = px_step >= longest * CHAR_PX + 10
    fontsize = 8.0 if px_step >= 14 else max(5.0, px_step * 0.55)
    action_h = 30.0 if horizontal else min(130.0, max(56.0, longest * CHAR_PX + 16))
    strip_h, holder_h, event_h, gap = 22.0, 22.0, 30.0, 8.0

    rows: list[tuple[str, float, float, Any]] = [('events', 0.0, event_h, None)]
    y = event_h + gap
    for a in agents:
        rows.append(('agent', y, action_h, a))
        y += action_h
        for r in humans_usage[a]:
            rows.append(('usage', y, strip_h, (a, r)))
            y += strip_h
        y += gap
    if record.holders:
        y += gap
        for r in resources:
            if r in record.holders:
                rows.append(('holder', y, holder_h, r))
                y += holder_h
    rows_h = y
    title_h, axis_h, legend_h = 44.0, 40.0, 60.0
    fig = _new_figure(width_px, title_h + rows_h + axis_h + legend_h)
    ax = _axes(fig, left, title_h, plot_w, rows_h)
    ax.set_ylim(rows_h, 0)
    _step_axis(ax, steps, plot_w, 'step (world clock)')
    index = {s: i for i, s in enumerate(steps)}
    agent_colour = {a: _AGENT_COLOURS[i % len(_AGENT_COLOURS)] for i, a in enumerate(agents)}
    verb_colour: dict[str, str] = {}

    title = record.title or 'episode'
    fig.text(8 / width_px, 1 - 10 / fig.bbox.height, title, ha='left', va='top', fontsize=12,
             fontweight='bold')

    for kind, y0, h, key in rows:
        if kind == 'events':
            _row_label(ax, y0 + h / 2, 're-plans, conflicts', 8, colour='#444444')
        elif kind == 'agent':
            reached = record.goals_reached.get(key)
            text = key + (f'\n(goal at step {reached})' if reached is not None else '')
            _row_label(ax, y0 + h / 2, text, 9, 'bold', agent_colour[key])
            actions = record.actions.get(key, [None] * n)
            idle = [x is None or x.noop for x in actions]
            for first, last, is_idle in _spans(idle):
                if is_idle:
                    ax.add_artist(Rectangle((steps[first] - 0.5, y0 + 2), last - first + 1,
                                           h - 4, facecolor=IDLE, edgecolor='none'))
            for i, x in enumerate(actions):
                if x is None or x.noop:
                    continue
                verb = short_label(replace(x, succeeded=True), key, resources)
                verb = verb.split(' ')[0] if not verb.startswith('→') else '→'
                colour = verb_colour.setdefault(verb, _PALETTE[len(verb_colour) % len(_PALETTE)])
                ax.add_artist(Rectangle((steps[i] - 0.5, y0 + 2), 1, h - 4, facecolor=colour,
                                       edgecolor=FAILED if not x.succeeded else 'white',
                                       hatch='///' if not x.succeeded else None,
                                       linewidth=1.2 if not x.succeeded else 0.6))
                if px_step >= 8:
                    ax.text(steps[i], y0 + h / 2, labels[key][i], ha='center', va='center',
                            rotation=0 if horizontal else 90, fontsize=fontsize,
                            color=FAILED if not x.succeeded else 'black',
                            fontweight='bold' if not x.succeeded else 'normal',
                            bbox=None if x.succeeded else {'facecolor': 'white', 'alpha': 0.85,
                                                           'edgecolor': 'none', 'pad': 1})
            if reached is not None and reached in index:
                ax.plot([reached], [y0 + 3], marker='*', markersize=13, color='#ffd700',
                        markeredgecolor='black', markeredgewidth=0.7, zorder=5)
        elif kind == 'usage':
            human, resource = key
            _row_label(ax, y0 + h / 2, f'{resource} usage (predicted)', 8, colour='#444444')
            _heat_cells(ax, steps, list(record.usage[key]), y0, h, px_step >= 22,
                        min(7.0, fontsize))
            holders = list(record.holders.get(resource, [''] * n))
            # in use in step t, as G^λ(t) counts it: held before (s_{t-1}) or after (s_t) it
            held = [holder == human or (i > 0 and holders[i - 1] == human)
                    for i, holder in enumerate(holders)]
            for first, last, is_held in _spans(held):
                if is_held:
                    ax.add_artist(Rectangle((steps[first] - 0.5, y0 + 0.5), last - first + 1,
                                           h - 1, facecolor='none', edgecolor='black',
                                           linewidth=1.4, zorder=4))
        elif kind == 'holder':
            _row_label(ax, y0 + h / 2, f'{key} held by', 8)
            for first, last, holder in _spans(list(record.holders[key])):
                width = last - first + 1
                ax.add_artist(Rectangle((steps[first] - 0.5, y0 + 1), width, h - 2,
                                       facecolor=agent_colour.get(holder, '#7f7f7f')
                                       if holder else 'white',
                                       edgecolor='#cccccc' if not holder else 'white',
                                       linewidth=0.5, alpha=0.55 if holder else 1.0))
                text = _fit(holder, width * px_step - 4)
                if text:
                    ax.text((steps[first] + steps[last]) / 2, y0 + h / 2, text, ha='center',
                            va='center', fontsize=min(8.0, fontsize))

    # re-plans: a triangle at the boundary before their step, counted; dotted when changed
    per_step: dict[int, list[Replan]] = {}
    for rp in record.replans:
        per_step.setdefault(rp.step, []).append(rp)
    event_y = rows[0][1] + rows[0][2] / 2
    for step, plans in sorted(per_step.items()):
        changed = any(p.changed for p in plans)
        bad = any(p.status not in ('OPTIMAL', 'FEASIBLE') for p in plans)
        x = step - 0.5
        ax.plot([x], [event_y - 4], marker='v', markersize=7,
                color='#ff7f0e' if bad else REPLAN_CHANGED if changed else REPLAN_SAME,
                zorder=5)
        if len(plans) > 1 and px_step >= 14:
            ax.text(x + 0.18, event_y - 4, str(len(plans)), fontsize=6.5, va='center')
        if changed:
            ax.axvline(x, ymin=0, ymax=1 - event_h / rows_h, color=REPLAN_CHANGED,
                       linestyle=':', linewidth=1.0, alpha=0.7, zorder=3)
    for conflict in record.conflicts:
        ax.axvline(conflict.step, ymin=0, ymax=1 - event_h / rows_h, color=CONFLICT,
                   linewidth=2.0, alpha=0.8, zorder=2.5)  # under the labels
        ax.text(conflict.step, event_y + 8, conflict.resource, ha='center', va='center',
                fontsize=7, color=CONFLICT, fontweight='bold')

    handles = [
        Line2D([], [], marker='v', linestyle='none', color=REPLAN_CHANGED,
               label='re-plan, plan changed (dotted line)'),
        Line2D([], [], marker='v', linestyle='none', color=REPLAN_SAME,
               label='re-plan, same plan'),
        Line2D([], [], color=CONFLICT, linewidth=2, label='actual conflict'),
        Patch(facecolor='white', edgecolor=FAILED, hatch='///', label='failed action (✗)'),
        Patch(facecolor=IDLE, label='idle (noop)'),
        Line2D([], [], marker='*', linestyle='none', color='#ffd700', markeredgecolor='black',
               markersize=11, label='goal reached'),
        Patch(facecolor='none', edgecolor='black', linewidth=1.4,
              label='actually in use (held before or after the step)'),
        Patch(facecolor='#fafafa', edgecolor='#d8d8d8', hatch='....',
              label='no profile yet'),
    ]
    legend_top = title_h + rows_h + axis_h
    bar_w = min(300.0, plot_w * 0.3)
    fig.legend(handles=handles, loc='upper left', frameon=False, fontsize=8,
               ncol=4 if width_px >= 1200 else 2, columnspacing=1.2, handlelength=1.6,
               bbox_to_anchor=(left / width_px, 1 - legend_top / fig.bbox.height))
    _colorbar(fig, width_px - right - bar_w, legend_top + 6, bar_w,
              'predicted usage probability G(t)')
    return _save(fig, path)


# -- the recognition figure -------------------------------------------------------------------
def _profile_label(profile: Any, several_sources: bool) -> str:
    what = (f'{profile.resource} usage' if profile.kind is ProfileKind.USAGE
            else str(profile.fluent))
    return f'{profile.source_agent}: {what}' if several_sources and profile.source_agent \
        else what


def recognition_figure(goals: Sequence[tuple[str, float]], profiles: ProfileSet,
                       path: str | os.PathLike[str], width_px: int = DEFAULT_WIDTH,
                       real_goal: str | None = None, title: str = '') -> Path:
    """Draw the goal posterior and the profiles into the PNG ``path``, ``width_px`` wide.

    ``goals``: (goal text, posterior) pairs, drawn most probable first; ``real_goal`` (a goal
    text) is drawn in another colour. Profiles: every usage profile and every fluent profile
    that is not all zero, one heat strip each, over absolute steps origin..origin+length-1.
    Returns the path.
    """
    from matplotlib.patches import Patch

    ranked = sorted(goals, key=lambda g: -g[1])
    shown = [p for p in profiles.profiles
             if p.kind is ProfileKind.USAGE or any(v > 0 for v in p.values)]
    shown.sort(key=lambda p: (p.source_agent, p.resource, p.kind.value, str(p.fluent)))
    several = len({p.source_agent for p in shown}) > 1
    prof_labels = [_profile_label(p, several) for p in shown]

    right = 70.0
    max_left = 0.5 * width_px
    goal_left = min(max_left, max((len(g) for g, _ in ranked), default=10) * CHAR_PX + 24)
    goal_left = max(goal_left, 120.0)
    bar_h = 22.0
    goals_h = max(1, len(ranked)) * bar_h
    title_h, goals_axis_h, gap = 44.0, 44.0, 40.0
    strip_h = 24.0
    prof_h = strip_h * max(1, len(shown))
    prof_axis_h, legend_h = 40.0, 50.0
    height = title_h + goals_h + goals_axis_h + gap + prof_h + prof_axis_h + legend_h
    fig = _new_figure(width_px, height)
    fig.text(8 / width_px, 1 - 10 / fig.bbox.height,
             title or f'goal recognition: {len(ranked)} goals, profiles from step '
             f'{profiles.origin_step}', ha='left', va='top', fontsize=12, fontweight='bold')

    ax = _axes(fig, goal_left, title_h, width_px - goal_left - right, goals_h)
    ax.set_ylim(len(ranked) - 0.5 if ranked else 0.5, -0.5)
    ax.set_xlim(0, 1)
    colours = ['#ff7f0e' if real_goal is not None and g == real_goal else '#1f77b4'
               for g, _ in ranked]
    ax.barh(range(len(ranked)), [p for _, p in ranked], height=0.7, color=colours)
    ax.set_yticks(range(len(ranked)),
                  [_fit(g, goal_left - 14) for g, _ in ranked], fontsize=8)
    for i, (_, p) in enumerate(ranked):
        ax.text(min(p, 1.0) + 0.005, i, f'{p:.3f}', va='center', fontsize=8, clip_on=False)
    ax.tick_params(axis='x', labelsize=8)
    ax.set_xlabel('posterior P(G | θ)', fontsize=9, labelpad=2)
    ax.grid(True, axis='x', alpha=0.3)
    ax.set_axisbelow(True)
    for side in ('top', 'right'):
        ax.spines[side].set_visible(False)
    if not ranked:
        ax.text(0.5, 0, 'no goals', ha='center', va='center', fontsize=9)
    if real_goal is not None and real_goal in {g for g, _ in ranked}:
        ax.legend(handles=[Patch(color='#ff7f0e', label='real goal')], fontsize=8,
                  loc='lower right', frameon=False)

    prof_left = max(120.0, min(max_left, max((len(t) for t in prof_labels), default=10)
                               * CHAR_PX + 24))
    prof_top = title_h + goals_h + goals_axis_h + gap
    plot_w = width_px - prof_left - right
    pax = _axes(fig, prof_left, prof_top, plot_w, prof_h)
    pax.set_title(f'profiles (origin step {profiles.origin_step} = now; step t of a profile is '
                  f'absolute step {profiles.origin_step} + t)', fontsize=9, loc='left',
                  pad=4)
    length = max(1, profiles.length)
    xs = list(range(profiles.origin_step, profiles.origin_step + length))
    pax.set_ylim(prof_h, 0)
    _step_axis(pax, xs, plot_w, 'step')
    px_step = plot_w / length
    if not shown:
        pax.text(0.5, prof_h / 2, 'no profiles (no resources)', ha='center', va='center',
                 transform=pax.get_yaxis_transform(), fontsize=9)
    for i, (p, label) in enumerate(zip(shown, prof_labels, strict=True)):
        y0 = i * strip_h
        _heat_cells(pax, xs, list(p.values), y0 + 1, strip_h - 2, px_step >= 22,
                    7.0 if px_step >= 26 else 6.0)
        _row_label(pax, y0 + strip_h / 2, _fit(label, prof_left - 14), 8)
    bar_w = min(300.0, plot_w * 0.3)
    _colorbar(fig, width_px - right - bar_w, prof_top + prof_h + prof_axis_h + 4, bar_w,
              'usage: in use in step t; fluent: holds throughout t')
    return _save(fig, path)
