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
Write the contact-sequence bags of ``test/data`` (provenance of the test data).

Run ``python scripts/make_test_bags.py`` from anywhere; it rewrites ``test/data/<scenario>/``
deterministically. Each bag holds the two input messages of one seed scenario, as
``planner_node`` receives them: the ``geometry_msgs/PoseArray`` on ``/contact_sequence``,
then the ``std_msgs/Float64MultiArray`` on ``/contact_sequence/dims`` (layout:
``msg_defs/ContactSequence.md``), both stamped with the scenario's fixed stamp.
"""

import argparse
from pathlib import Path
import shutil
import sys
from typing import List, Optional

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from giwc_planner.formats.cdr import serialize  # noqa: E402
from giwc_planner.formats.messages import encode_sequence  # noqa: E402
from giwc_planner.formats.scenarios import load_scenario  # noqa: E402
from giwc_planner.formats.topics import offered_qos_yaml, TOPICS  # noqa: E402
from giwc_planner.recording import BagRecorder  # noqa: E402

#: Scenarios written by default, in stamp order.
SCENARIOS = ('flat_straight', 'oblique', 'stairs', 'wall_climb', 'box')
#: Stamp of the first scenario [ns] (2023-11-14T22:13:20Z); scenario ``i`` adds ``i`` s.
BASE_STAMP_NS = 1_700_000_000_000_000_000
#: Log time of the dims message after its PoseArray [ns].
DIMS_DELAY_NS = 1_000_000
#: Planning frame of the sequences.
FRAME_ID = 'world'
OUTPUT_DIR = REPO / 'test' / 'data'


def scenario_stamp_ns(index: int) -> int:
    """Return the stamp [ns] of the ``index``-th scenario of :data:`SCENARIOS`."""
    return BASE_STAMP_NS + index * 1_000_000_000


def write_bag(name: str, stamp_ns: int, output_dir: Path) -> Path:
    """
    Write the bag of one scenario, replacing an existing one.

    Parameters
    ----------
    name : str
        Built-in scenario name.
    stamp_ns : int
        Stamp of the sequence and log time of its PoseArray [ns].
    output_dir : Path
        Directory receiving the bag directory ``<name>/``.

    Returns
    -------
    Path
        The bag directory.

    """
    scenario = load_scenario(name)
    poses, dims = encode_sequence(scenario.sequence, stamp_ns, FRAME_ID)
    bag_dir = output_dir / name
    if bag_dir.exists():
        shutil.rmtree(bag_dir)
    with BagRecorder(str(bag_dir)) as bag:
        for topic, values, log_ns in (('contact_sequence', poses, stamp_ns),
                                      ('contact_sequence/dims', dims, stamp_ns + DIMS_DELAY_NS)):
            type_name = TOPICS[topic].type_name
            bag.add_topic('/' + topic, type_name, offered_qos_yaml(topic))
            bag.write('/' + topic, serialize(type_name, values), log_ns)
    return bag_dir


def main(argv: Optional[List[str]] = None) -> int:
    """Write the bags; return the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--output-dir', type=Path, default=OUTPUT_DIR,
                        help=f'where the bag directories go (default: {OUTPUT_DIR})')
    args = parser.parse_args(argv)
    args.output_dir.mkdir(parents=True, exist_ok=True)
    for index, name in enumerate(SCENARIOS):
        bag_dir = write_bag(name, scenario_stamp_ns(index), args.output_dir)
        size = sum(path.stat().st_size for path in bag_dir.iterdir())
        print(f'{bag_dir}: stamp {scenario_stamp_ns(index)}, {size} bytes')
    return 0


if __name__ == '__main__':
    sys.exit(main())
