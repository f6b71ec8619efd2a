# Copyright 2026 The giwc_planner Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
``giwc-sim``: close the loop on a point-mass CoM and report whether the re-plans hold.

::

    giwc-sim flat_straight --push 2.5,0.1,0,0 --rate 10 --horizon 2 --json
    giwc-sim walk_rough_24 --mode full --out out/          # MCAP + figure
    giwc-sim flat_straight --sweep --cop-margin 0.01 --out out/   # recoverable pushes

The simulation is :mod:`giwc_planner.online.simulation` (robot model, disturbances,
independent check of every executed step). ``SCENARIO`` is a built-in scenario, a scenario
file, or a generated walk (``walk_flat_24``, ``walk_rough_96``, ``walk_rough_6_s3``: see
:mod:`giwc_planner.online.walks`); ``max_steps`` and ``max_surfaces`` are raised to fit it
(an offline run is not hostile input). ``--json`` prints one line (``scenario``, ``status``,
``goal_error_m``, ``executed_steps``, ``infeasible_steps``, ``replans``,
``replan_median_ms``, ``replan_p99_ms``, ``worst_margin``, ``mode``, and more). ``--out DIR``
writes ``DIR/<scenario>_sim.mcap`` (JSON-encoded channels, readable by Foxglove and the
``mcap`` library, no ROS needed) and ``DIR/<scenario>_sim.png`` (planned and executed CoM,
pushes marked). ``--sweep`` bisects the largest recoverable push per direction for each
mode and each ``--sweep-margins`` pair, prints a table, recommends margins and (with
``--out``) draws ``DIR/<scenario>_sweep.png`` and writes ``DIR/<scenario>_sweep.json``.

Exit status: 0 when the run is ``ok`` (for ``--sweep``: when it ran), 1 when it is not, 2 for
bad input.
"""

import argparse
import json
import os
import sys
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..exceptions import failure_status, GiwcPlannerError
from ..formats.scenarios import list_scenarios, load_scenario, Scenario
from ..geometry.schedule import compute_stance_schedule
from ..online.simulation import (DEFAULT_HORIZON_S, DIRECTIONS, Disturbances, MODES, Push,
                                 recommend_margins, ROBOT_MODELS, run_sweep, simulate,
                                 SimulationResult)
from ..online.walks import make_walk, parse_walk_name
from ..settings import load_parameters_file, PlannerSettings, settings_from_parameters

#: Margin pairs ``(cop_margin [m], friction_margin [-])`` of the default sweep.
SWEEP_MARGINS = ((0.0, 0.0), (0.005, 0.0), (0.01, 0.0), (0.02, 0.0), (0.03, 0.0),
                 (0.01, 0.2), (0.02, 0.2))


def load_any_scenario(name: str) -> Scenario:
    """Return a generated walk (``walk_<terrain>_<n>[_s<seed>]``) or a scenario."""
    try:
        terrain, count, seed = parse_walk_name(name)
    except ValueError:
        return load_scenario(name)
    return make_walk(count, terrain, seed)


def fit_limits(settings: PlannerSettings, scenario: Scenario) -> PlannerSettings:
    """Return settings whose ``max_steps`` and ``max_surfaces`` admit the scenario."""
    sequence = scenario.sequence
    steps = int(round(sequence.duration / settings.dt))
    overrides = {}
    if steps > settings.max_steps:
        overrides['max_steps'] = steps
    if len(sequence.phases) > settings.max_surfaces:
        overrides['max_surfaces'] = len(sequence.phases)
    return settings.with_overrides(overrides) if overrides else settings


def parse_push(text: str) -> Push:
    """Parse ``T,VX,VY,VZ`` [s, m/s] into a Push (argparse type)."""
    try:
        values = [float(item) for item in text.split(',')]
    except ValueError as err:
        raise argparse.ArgumentTypeError(f'push {text!r}: expected T,VX,VY,VZ numbers') \
            from err
    if len(values) != 4 or not all(np.isfinite(values)) or values[0] < 0.0:
        raise argparse.ArgumentTypeError(f'push {text!r}: expected T,VX,VY,VZ with T >= 0 s')
    return Push(values[0], tuple(values[1:]))


def parse_margins(text: str) -> List[Tuple[float, float]]:
    """Parse ``COP:FRICTION,COP:FRICTION`` (a bare ``COP`` means friction 0)."""
    pairs = []
    for item in text.split(','):
        parts = item.split(':')
        try:
            cop = float(parts[0])
            friction = float(parts[1]) if len(parts) > 1 else 0.0
        except (ValueError, IndexError) as err:
            raise argparse.ArgumentTypeError(f'margins {text!r}: expected COP[:FRICTION],...') \
                from err
        pairs.append((cop, friction))
    return pairs


def build_parser() -> argparse.ArgumentParser:
    """Return the command line parser."""
    parser = argparse.ArgumentParser(
        prog='giwc-sim', description='Closed-loop re-planning on a point-mass CoM.')
    parser.add_argument('scenario', help=f'built-in ({", ".join(list_scenarios())}), a YAML '
                        'file or a walk (walk_flat_24, walk_rough_96, ...)')
    parser.add_argument('--push', action='append', type=parse_push, default=[],
                        metavar='T,VX,VY,VZ', help='velocity impulse [s, m/s] (repeatable)')
    parser.add_argument('--rate', type=float, default=10.0, help='re-plans per second')
    parser.add_argument('--horizon', type=float, default=None,
                        help='receding window [s] (default: horizon parameter, else 2)')
    parser.add_argument('--mode', choices=MODES, default='receding')
    parser.add_argument('--params', help='ROS 2 parameters file (default: built-in defaults)')
    parser.add_argument('--cop-margin', type=float, help='override cop_margin [m]')
    parser.add_argument('--friction-margin', type=float, help='override friction_margin')
    parser.add_argument('--mass-error', type=float, default=0.1,
                        help='true mass / planner mass - 1 (default: %(default)s)')
    parser.add_argument('--robot', choices=ROBOT_MODELS, default='acceleration',
                        help='robot model (default: %(default)s)')
    parser.add_argument('--noise-position', type=float, default=0.001,
                        help='measured position noise, std per axis [m] (default: %(default)s)')
    parser.add_argument('--noise-velocity', type=float, default=0.01,
                        help='measured velocity noise, std per axis [m/s] '
                             '(default: %(default)s)')
    parser.add_argument('--seed', type=int, default=0, help='noise seed')
    parser.add_argument('--nominal', action='store_true',
                        help='no mass error and no noise (overrides the three above)')
    parser.add_argument('--json', action='store_true', help='print one JSON line')
    parser.add_argument('--out', help='directory for the MCAP and the figures')
    parser.add_argument('--sweep', action='store_true',
                        help='largest recoverable push per direction, mode and margins')
    parser.add_argument('--sweep-directions', default=','.join(DIRECTIONS),
                        help='comma-separated, of %(default)s')
    parser.add_argument('--sweep-modes', default=','.join(MODES), help='comma-separated')
    parser.add_argument('--sweep-margins', type=parse_margins,
                        default=list(SWEEP_MARGINS), metavar='COP[:FRICTION],...',
                        help='margin pairs of the receding mode (default: '
                        + ','.join(f'{c:g}:{f:g}' for c, f in SWEEP_MARGINS) + ')')
    parser.add_argument('--sweep-time', type=float, help='push time [s] (default: mid single '
                        'support after a third of the walk)')
    parser.add_argument('--sweep-max', type=float, default=1.0, help='largest push [m/s]')
    parser.add_argument('--sweep-resolution', type=float, default=0.01,
                        help='bisection resolution [m/s]')
    return parser


def make_disturbances(args: argparse.Namespace) -> Disturbances:
    """Return the disturbances of the command line."""
    if args.nominal:
        return Disturbances(0.0, 0.0, 0.0, args.seed, args.robot)
    return Disturbances(args.mass_error, args.noise_position, args.noise_velocity, args.seed,
                        args.robot)


def write_mcap(path: str, result: SimulationResult) -> str:
    """
    Write a run to an MCAP file with JSON-encoded channels; return the path.

    Channels: ``/giwc_sim/reference`` (the accepted plan), ``/giwc_sim/plan`` (every
    re-plan: start time, terminal, positions), ``/giwc_sim/executed`` (every interval:
    true state, commanded acceleration, check residual, margin), ``/giwc_sim/push``,
    ``/giwc_sim/failure`` and ``/giwc_sim/summary``; log times are simulated times [ns].
    """
    from mcap.writer import CompressionType, Writer  # only when writing

    def nanoseconds(seconds: float) -> int:
        return int(round(seconds * 1e9))

    schema = json.dumps({'type': 'object'}).encode()
    with open(path, 'wb') as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD)
        writer.start(profile='', library='giwc-sim')
        schema_id = writer.register_schema('giwc_sim.Record', 'jsonschema', schema)
        channels = {topic: writer.register_channel(f'/giwc_sim/{topic}', 'json', schema_id)
                    for topic in ('reference', 'plan', 'executed', 'push', 'failure',
                                  'summary')}

        def add(topic: str, seconds: float, record: Dict[str, object]):
            stamp = nanoseconds(seconds)
            writer.add_message(channels[topic], stamp, json.dumps(record).encode(), stamp)

        reference = result.reference
        add('reference', 0.0, {'start_time_s': reference.start_time_s,
                               'times_s': reference.times.tolist(),
                               'positions_m': reference.positions.tolist()})
        messages = [(plan.start_time_s, 'plan', {
            'start_time_s': plan.start_time_s, 'terminal': plan.terminal,
            'iterations': plan.iterations, 'solve_time_s': plan.solve_time_s,
            'positions_m': plan.positions.tolist()}) for plan in result.plans]
        for k in range(len(result.residuals)):
            messages.append((float(result.times[k]), 'executed', {
                't_s': float(result.times[k]), 'position_m': result.positions[k].tolist(),
                'velocity_m_s': result.velocities[k].tolist(),
                'commanded_acceleration_m_s2': result.commanded[k].tolist(),
                'residual': float(result.residuals[k]),
                'margin': _json_float(result.margins[k])}))
        messages += [(push.time_s, 'push', {'t_s': push.time_s,
                                            'velocity_m_s': list(push.velocity)})
                     for push in result.pushes]
        messages += [(float(failure['time_s']), 'failure', failure)
                     for failure in result.failures]
        messages.sort(key=lambda item: item[0])
        for seconds, topic, record in messages:
            add(topic, seconds, record)
        add('summary', float(result.times[-1]), result.summary())
        writer.finish()
    return path


def _json_float(value: float) -> Optional[float]:
    value = float(value)
    return value if np.isfinite(value) else None


def plot_run(path: str, result: SimulationResult, title: str) -> str:
    """Draw planned (reference) vs executed CoM, pushes marked; return the PNG path."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # only when drawing
    from matplotlib.figure import Figure
    figure = Figure(figsize=(12, 7.5), layout='constrained')
    FigureCanvasAgg(figure)
    top = figure.add_subplot(1, 2, 1)
    reference, executed = result.reference.positions, result.positions
    top.plot(reference[:, 0], reference[:, 1], '--', color='0.4', label='planned (reference)')
    top.plot(executed[:, 0], executed[:, 1], '-', color='C0', label='executed')
    bad = result.residuals > result.tolerance
    if np.any(bad):
        top.plot(executed[:-1][bad, 0], executed[:-1][bad, 1], 'x', color='C3',
                 label='unrealizable step')
    for push in result.pushes:
        k = min(int(round(push.time_s / (result.times[1] - result.times[0]))),
                len(executed) - 1)
        top.annotate('', xy=executed[k, :2] + 0.5 * np.asarray(push.velocity[:2]),
                     xytext=executed[k, :2],
                     arrowprops={'arrowstyle': '->', 'color': 'C3', 'lw': 2})
    top.plot([], [], color='C3', label='push (0.5 s x velocity)')
    top.set_xlabel('x [m]')
    top.set_ylabel('y [m]')
    top.set_aspect('equal', adjustable='datalim')
    top.legend(loc='best', fontsize='small')
    top.set_title(title, fontsize='small')
    times = result.times
    for row, (label, axes) in enumerate((('x', 0), ('y', 1), ('z', 2))):
        panel = figure.add_subplot(3, 2, 2 * row + 2)
        panel.plot(result.reference.times, reference[:, axes], '--', color='0.4')
        panel.plot(times, executed[:, axes], '-', color='C0')
        for push in result.pushes:
            panel.axvline(push.time_s, color='C3', lw=1)
        for failure in result.failures:
            panel.axvline(float(failure['time_s']), color='C1', lw=0.5, alpha=0.5)
        panel.set_ylabel(f'{label} [m]')
        if row == 2:
            panel.set_xlabel('time [s] (red: pushes, orange: failed re-plans)')
    figure.savefig(path, dpi=110)
    return path


def plot_sweep(path: str, rows: Sequence[Dict[str, object]], title: str) -> str:
    """Draw the sweep: per-direction pushes by mode, and against the margins."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # only when drawing
    from matplotlib.figure import Figure
    figure = Figure(figsize=(12, 5), layout='constrained')
    FigureCanvasAgg(figure)
    bars, lines = figure.add_subplot(1, 2, 1), figure.add_subplot(1, 2, 2)
    directions = list(rows[0]['largest_push_m_s']) if rows else []
    pairs = sorted({(row['cop_margin'], row['friction_margin']) for row in rows})
    compared = [row for row in rows if (row['cop_margin'], row['friction_margin'])
                == _common_pair(rows)]
    width = 0.8 / max(len(compared), 1)
    for i, row in enumerate(compared):
        bars.bar(np.arange(len(directions)) + i * width,
                 [row['largest_push_m_s'][d] for d in directions], width, label=row['mode'])
    bars.set_xticks(np.arange(len(directions)) + 0.4 - width / 2, directions)
    bars.set_ylabel('largest recovered push [m/s]')
    common = _common_pair(rows)
    bars.set_title(f'modes, cop_margin {common[0]:g} m, friction_margin {common[1]:g}',
                   fontsize='small')
    bars.legend(fontsize='small')
    for friction in sorted({pair[1] for pair in pairs}):
        for mode in sorted({row['mode'] for row in rows}):
            selected = sorted((row for row in rows if row['mode'] == mode
                               and row['friction_margin'] == friction),
                              key=lambda row: row['cop_margin'])
            if not selected:
                continue
            lines.plot([row['cop_margin'] for row in selected],
                       [min(row['largest_push_m_s'].values()) for row in selected], 'o-',
                       label=f'{mode}, friction_margin {friction:g}: weakest direction')
    lines.set_xlabel('cop_margin [m]')
    lines.set_ylabel('largest recovered push [m/s]')
    lines.set_title(title, fontsize='small')
    lines.legend(fontsize='small')
    figure.savefig(path, dpi=110)
    return path


def _common_pair(rows: Sequence[Dict[str, object]]) -> Tuple[float, float]:
    """Return the margin pair that every mode of the sweep ran with (the first such)."""
    modes = {row['mode'] for row in rows}
    for row in rows:
        pair = (row['cop_margin'], row['friction_margin'])
        if all(any((other['cop_margin'], other['friction_margin']) == pair
                   and other['mode'] == mode for other in rows) for mode in modes):
            return pair
    return (rows[0]['cop_margin'], rows[0]['friction_margin']) if rows else (0.0, 0.0)


def format_sweep(rows: Sequence[Dict[str, object]]) -> str:
    """Return the sweep as a fixed-width table (largest recovered push per direction)."""
    directions = list(rows[0]['largest_push_m_s']) if rows else []
    lines = [f'{"mode":10s} {"cop [m]":>8s} {"friction":>8s} '
             + ' '.join(f'{d + " [m/s]":>10s}' for d in directions) + f' {"weakest":>8s}']
    for row in rows:
        pushes = row['largest_push_m_s']
        lines.append(f'{row["mode"]:10s} {row["cop_margin"]:8.3f} {row["friction_margin"]:8.2f} '
                     + ' '.join(f'{pushes[d]:10.3f}' for d in directions)
                     + f' {min(pushes.values()):8.3f}')
    return '\n'.join(lines)


def _format_run(record: Dict[str, object]) -> str:
    """Return a human summary of one run."""
    def ms(value):
        return '-' if value is None else f'{value:.2f}'
    text = (f'{record["scenario"]} [{record["mode"]}]: {record["status"]}; goal error '
            f'{record["goal_error_m"]:.4f} m, final speed {record["final_speed_m_s"]:.3f} '
            f'm/s; {record["executed_steps"]} executed steps, {record["infeasible_steps"]} '
            f'unrealizable (worst residual {record["worst_residual"]:.2e} body weights), '
            f'worst margin {record["worst_margin"]} body weights\n  {record["replans"]} '
            f're-plans: median {ms(record["replan_median_ms"])} ms, p99 '
            f'{ms(record["replan_p99_ms"])} ms, max {ms(record["replan_max_ms"])} ms; '
            f'{record["fallbacks"]} fallbacks, {len(record["failures"])} failures')
    for failure in record['failures'][:10]:
        text += f'\n  t = {failure["time_s"]:.2f} s: {failure["status"]}: ' \
                f'{str(failure["message"])[:140]}'
    return text


def run(argv: Optional[List[str]] = None) -> Tuple[Dict[str, object], int]:
    """Run ``giwc-sim``; return its JSON record and exit status (nothing printed)."""
    args = build_parser().parse_args(argv)
    record: Dict[str, object] = {'scenario': args.scenario}
    try:
        scenario = load_any_scenario(args.scenario)
        record['scenario'] = scenario.name
        parameters = load_parameters_file(args.params) if args.params else {}
        settings = settings_from_parameters(parameters).with_overrides(
            scenario.planner_overrides)
        overrides = {key: value for key, value in (('cop_margin', args.cop_margin),
                                                   ('friction_margin', args.friction_margin))
                     if value is not None}
        settings = fit_limits(settings.with_overrides(overrides), scenario)
        compute_stance_schedule(scenario.sequence, settings.dt, settings.allow_flight)
        disturbances = make_disturbances(args)
        if args.rate <= 0.0 or (args.horizon is not None and args.horizon <= 0.0):
            raise ValueError('--rate and --horizon must be > 0')
    except (GiwcPlannerError, ValueError) as err:
        record.update(status=failure_status(err) if isinstance(err, GiwcPlannerError)
                      else 'bad_input', message=str(err))
        return record, 2
    options = {'rate_hz': args.rate, 'horizon_s': args.horizon, 'disturbances': disturbances}
    if args.out:
        os.makedirs(args.out, exist_ok=True)
    try:
        if args.sweep:
            return _run_sweep(args, scenario, settings, options, record)
        result = simulate(scenario.sequence, settings, mode=args.mode, pushes=args.push,
                          keep_plans=bool(args.out), **options)
    except GiwcPlannerError as err:
        record.update(status=failure_status(err), message=f'reference plan: {err}')
        return record, 1
    record = result.summary()
    horizon = args.horizon or settings.horizon or DEFAULT_HORIZON_S
    record.update(rate_hz=args.rate, horizon_s=horizon if args.mode == 'receding' else 0.0,
                  cop_margin=settings.cop_margin,
                  friction_margin=settings.friction_margin,
                  disturbances={'mass_error': disturbances.mass_error,
                                'position_noise_m': disturbances.position_noise_m,
                                'velocity_noise_m_s': disturbances.velocity_noise_m_s,
                                'seed': disturbances.seed,
                                'robot_model': disturbances.robot_model})
    if args.out:
        base = os.path.join(args.out, f'{scenario.name}_sim')
        record['mcap'] = write_mcap(base + '.mcap', result)
        record['figure'] = plot_run(base + '.png', result, f'{scenario.name}: {args.mode}, '
                                    f'{record["status"]}')
    return record, 0 if record['status'] == 'ok' else 1


def _run_sweep(args, scenario, settings, options, record) -> Tuple[Dict[str, object], int]:
    """Run the sweep of ``--sweep``."""
    directions = [d for d in args.sweep_directions.split(',') if d]
    modes = [m for m in args.sweep_modes.split(',') if m]
    bad = [d for d in directions if d not in DIRECTIONS] + [m for m in modes if m not in MODES]
    if bad:
        record.update(status='bad_input', message=f'unknown sweep direction or mode {bad}')
        return record, 2
    base = (settings.cop_margin, settings.friction_margin)
    rows = run_sweep(scenario.sequence, settings, directions, modes, [base],
                     args.sweep_time, args.sweep_max, args.sweep_resolution,
                     progress=_progress(args), **options)
    margins = [pair for pair in args.sweep_margins if pair != base]
    if 'receding' in modes and margins:
        rows += run_sweep(scenario.sequence, settings, directions, ['receding'], margins,
                          args.sweep_time, args.sweep_max, args.sweep_resolution,
                          progress=_progress(args), **options)
    record.update(status='ok', sweep=[dict(row) for row in rows],
                  recommended=recommend_margins(rows), table=format_sweep(rows))
    if args.out:
        stem = os.path.join(args.out, f'{scenario.name}_sweep')
        record['figure'] = plot_sweep(stem + '.png', rows, f'{scenario.name}: receding '
                                      'mode against the margins')
        with open(stem + '.json', 'w', encoding='utf-8') as stream:
            json.dump(record, stream, indent=1)
        record['json'] = stem + '.json'
    return record, 0


def _progress(args):
    """Return a progress printer (stderr) unless ``--json``."""
    if args.json:
        return None

    def show(row):
        pushes = ', '.join(f'{d} {v:.3f}' for d, v in row['largest_push_m_s'].items())
        print(f'  {row["mode"]}, cop {row["cop_margin"]:g} m, friction '
              f'{row["friction_margin"]:g}: {pushes} m/s', file=sys.stderr, flush=True)
    return show


def main(argv: Optional[List[str]] = None) -> int:
    """Run the command line; return the exit status."""
    record, code = run(argv)
    if '--json' in (sys.argv[1:] if argv is None else argv):
        print(json.dumps({key: value for key, value in record.items() if key != 'table'}))
    elif 'sweep' in record:
        print(record['table'])
        print(f'recommended: {record["recommended"]}')
        for key in ('figure', 'json'):
            if key in record:
                print(f'  {key}: {record[key]}')
    elif 'executed_steps' in record:
        print(_format_run(record))
        for key in ('mcap', 'figure'):
            if key in record:
                print(f'  {key}: {record[key]}')
    else:
        print(f'giwc-sim: {record["scenario"]}: {record["status"]}: {record["message"]}',
              file=sys.stderr)
    return code


if __name__ == '__main__':
    sys.exit(main())
