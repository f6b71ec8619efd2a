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

"""The written-out Jacobian and Hessian of the CoM problem equal CasADi's derivatives."""

import casadi as ca
from giwc_planner.ocp.formulations import make_formulation, Shape
from giwc_planner.ocp.structure import OcpStructure
from giwc_planner.settings import DEFAULTS
import numpy as np
import pytest

# Formulation and shape per case; 'auto' is the hybrid, here with force-closure (row-free)
# steps 2, 3 and 6 (the last one).
CASES = {
    'face': ('face', Shape(0, (16, 38, 0, 38, 16, 16, 5))),
    'span': ('span', Shape(2)),
    'contact_wrench': ('contact_wrench', Shape(2, (2, 1, 1, 2, 2, 1, 2))),
    'auto': ('auto', Shape(2, (0, 0, -1, -1, 0, 0, -1))),
}


def build(case: str, velocity_axis: bool) -> OcpStructure:
    """Build a 6-step structure of a formulation."""
    name, shape = CASES[case]
    return OcpStructure(6, make_formulation(name), shape, velocity_axis, DEFAULTS)


@pytest.mark.parametrize('velocity_axis', [False, True])
@pytest.mark.parametrize('formulation', list(CASES))
def test_written_out_derivatives_match_casadi(formulation, velocity_axis):
    """At random points, jac_g and the Lagrangian Hessian equal CasADi's AD, entry by entry."""
    structure = build(formulation, velocity_axis)
    nlp = structure._nlp
    x, p, f, g = nlp['x'], nlp['p'], nlp['f'], nlp['g']
    lam_f = ca.MX.sym('lam_f')
    lam_g = ca.MX.sym('lam_g', g.shape[0])
    reference_jacobian = ca.Function('J', [x, p], [ca.jacobian(g, x)])
    reference_hessian = ca.Function('H', [x, p, lam_f, lam_g],
                                    [ca.triu(ca.hessian(lam_f * f + ca.dot(lam_g, g), x)[0])])
    ours_jacobian = structure._options['jac_g']
    ours_hessian = structure._options['hess_lag']
    ours_gradient = structure._options['grad_f']
    rng = np.random.default_rng(7)
    for _ in range(3):
        xv, pv = rng.normal(size=x.shape[0]), rng.normal(size=p.shape[0])
        fv, lam_gv = rng.normal(), rng.normal(size=g.shape[0])
        value, jacobian = ours_jacobian(xv, pv)
        np.testing.assert_allclose(np.array(value), np.array(ca.Function('g', [x, p], [g])(
            xv, pv)), atol=1e-12)
        np.testing.assert_allclose(jacobian.full(), reference_jacobian(xv, pv).full(),
                                   atol=1e-12)
        np.testing.assert_allclose(ours_hessian(xv, pv, fv, lam_gv).full(),
                                   reference_hessian(xv, pv, fv, lam_gv).full(), atol=1e-12)
        _, gradient = ours_gradient(xv, pv)
        np.testing.assert_allclose(np.array(gradient).ravel(), np.array(
            ca.Function('G', [x, p], [ca.gradient(f, x)])(xv, pv)).ravel(), atol=1e-12)
