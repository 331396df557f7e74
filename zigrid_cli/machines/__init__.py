"""Synchronous generating units: machine models, exciters, governors, stabilisers.

The tree is the registry: each model is one module in the folder of its axis,
listed once below. A module holds the model's parameter block(s) (``PARAMS``:
pydantic, with units, ranges and defaults; ``pack``, ``init_states``), the columns
it takes (``K`` parameters, ``S`` states; layout.py), its compiled equations and
its limits:

- ``models/``       machine models (``derivs``, ``flux``): genrou, two_axis, gensal
- ``exciters/``     exciters (``derivs``, optional ``clamp``, ``step_constant``);
                    ``common.py`` the blocks they share
- ``governors/``    governors (``derivs``, ``clamp``)
- ``stabilizers/``  power-system stabilisers (``derivs``)
- ``compensators/`` voltage compensators ahead of the exciter (``voltage``)
- ``unit.py``       a unit = machine + exciter + governor + stabiliser: packing,
                    its network branch, its initialisation
- ``kernel.py``     the family's compiled stages (predict the EMF, correct the
                    states), which dispatch to the registered models
- ``layout.py``     the arrays' named columns, taken by the models

Adding an exciter: its module in ``exciters/`` and one line in ``EXCITERS``; the
scenario schema, the PSS/E reader's tables, ``zigrid params`` and the kernel's
dispatch follow from the registry (docs/method.md, "How to add a model").
"""

from zigrid_cli.machines import layout
from zigrid_cli.machines.exciters import esst3a, exdc2, exst1, ieeet1, sexs
from zigrid_cli.machines.governors import tgov1
from zigrid_cli.machines.models import genrou, two_axis
from zigrid_cli.machines.stabilizers import ieeest
from zigrid_cli.registry import Registry

# a model added later is imported after the others: its new columns come last
from zigrid_cli.machines.exciters import esst1a  # noqa: E402, I001
from zigrid_cli.machines.governors import gast, hygov, ieeeg1, ieesgo  # noqa: E402, I001
from zigrid_cli.machines.exciters import esdc1a, esdc2a  # noqa: E402, I001
from zigrid_cli.machines.stabilizers import st2cut  # noqa: E402, I001
from zigrid_cli.machines.models import gensal  # noqa: E402, I001
from zigrid_cli.machines.exciters import ieeet2, scrx  # noqa: E402, I001
from zigrid_cli.machines.stabilizers import stab2a  # noqa: E402, I001
from zigrid_cli.machines.compensators import ieeevc  # noqa: E402, I001

#: machine models (``machine: {model: ...}``); a unit always has one
MACHINES = Registry("machine", [genrou, two_axis, gensal])
#: governors (``governor:``; none: constant mechanical torque)
GOVERNORS = Registry("governor", [tgov1, ieeeg1, hygov, gast, ieesgo])
#: exciters (``exciter:``; none: constant field voltage)
EXCITERS = Registry("exciter", [ieeet1, exdc2, sexs, exst1, esst3a, esst1a, esdc1a, esdc2a, ieeet2, scrx])
#: power-system stabilisers (``stabilizer:``)
STABILIZERS = Registry("stabilizer", [ieeest, st2cut, stab2a])
#: voltage compensators (``compensator:``; none: the exciter regulates the terminal voltage)
COMPENSATORS = Registry("compensator", [ieeevc])

layout.finish()
