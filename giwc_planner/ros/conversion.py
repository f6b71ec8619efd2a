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
Message dicts to rclpy message objects, generically.

The planner builds its messages as plain dicts (:mod:`giwc_planner.formats.messages`); this
turns them into the message classes the node publishes, by the classes' own field types.
"""

from array import array
import importlib
from typing import Any, Dict, Tuple

import numpy as np

_CLASSES: Dict[str, type] = {}
_FIELDS: Dict[type, Dict[str, Tuple[str, str]]] = {}


def message_class(type_name: str) -> type:
    """Return the class of ``pkg/msg/Type`` (or ``pkg/Type``), imported once."""
    cls = _CLASSES.get(type_name)
    if cls is None:
        package, _, name = type_name.replace('/msg/', '/').partition('/')
        cls = getattr(importlib.import_module(f'{package}.msg'), name)
        _CLASSES[type_name] = cls
    return cls


def _fields(cls: type) -> Dict[str, Tuple[str, str]]:
    """Return per field ``(kind, element type)``: kind 'message', 'messages' or 'value'."""
    fields = _FIELDS.get(cls)
    if fields is None:
        fields = {}
        for name, kind in cls.get_fields_and_field_types().items():
            inner = kind[len('sequence<'):-1].split(',')[0] if kind.startswith('sequence<') \
                else kind.split('[')[0]
            if '/' not in inner:
                fields[name] = ('bytes' if inner in ('octet', 'byte') else 'value', inner)
            else:
                sequence = kind.startswith('sequence<') or kind.endswith(']')
                fields[name] = ('messages' if sequence else 'message', inner)
        _FIELDS[cls] = fields
    return fields


def to_message(type_name: str, values: Dict[str, Any]):
    """
    Build a message object from a dict of its fields (missing fields keep their default).

    Parameters
    ----------
    type_name : str
        ``pkg/msg/Type``.
    values : dict
        Field values: dicts for nested messages, lists of dicts for sequences of messages,
        numbers, strings, lists or numpy arrays for the rest.

    Returns
    -------
    object
        The message.

    """
    cls = message_class(type_name)
    message = cls()
    fields = _fields(cls)
    for name, value in values.items():
        kind, inner = fields[name]
        if kind == 'message':
            value = to_message(inner, value)
        elif kind == 'messages':
            value = [to_message(inner, item) for item in value]
        elif kind == 'bytes' and isinstance(value, int):
            value = bytes([value])
        elif isinstance(value, np.ndarray):
            if inner == 'double' and value.ndim == 1:
                doubles = array('d')
                doubles.frombytes(np.ascontiguousarray(value, dtype=np.float64).tobytes())
                value = doubles
            else:
                value = value.tolist() if value.ndim else value.item()
        setattr(message, name, value)
    return message
