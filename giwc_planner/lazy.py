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

"""Public names of a package imported from their submodules on first use (PEP 562)."""

import importlib
import sys
from typing import Callable, Dict, List, Sequence, Tuple


def lazy_exports(package: str, exports: Dict[str, str], public: Sequence[str]
                 ) -> Tuple[Callable[[str], object], Callable[[], List[str]]]:
    """
    Return a package's module-level ``__getattr__`` and ``__dir__`` for lazy names.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    exports : dict
        Public name -> relative name of the submodule that defines it (``'.plan'``).
    public : sequence of str
        The package's ``__all__``.

    Returns
    -------
    tuple
        ``(__getattr__, __dir__)``: the first imports a name's submodule on first use and
        keeps the name in the package (later lookups do not come back); the second lists the
        package's names with the public ones.

    """
    def getattr_(name: str):
        module = exports.get(name)
        if module is None:
            raise AttributeError(f'module {package!r} has no attribute {name!r}')
        value = getattr(importlib.import_module(module, package), name)
        setattr(sys.modules[package], name, value)
        return value

    def dir_() -> List[str]:
        return sorted(set(vars(sys.modules[package])) | set(public))

    return getattr_, dir_
