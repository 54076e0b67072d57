"""Policies: one protocol (`reset(obs, task)`, `act(obs) -> action | None`), one registry.

    from lfd.policies import POLICIES, PolicyOptions, make_policy
    POLICIES.names()        # ['cvrzs_pick', 'dinobot', 'lerobot', 'mobile_fsm', 'replay']

The registry lives in `lfd.policies.base`; the implementations register themselves when this
package imports them (replay and dinobot: lfd.policies.replay; cvrzs_pick: lfd.policies.cvrzs_pick;
lerobot checkpoints: lfd.policies.lerobot; mobile_fsm: lfd.policies.mobile).  Heavy imports (torch, mujoco, lerobot) stay inside them.
"""

from lfd.policies.base import POLICIES, Policy, PolicyOptions, make_policy, policies_for
from lfd.policies import cvrzs_pick, lerobot, mobile, replay  # noqa: F401,E402  register their policies

__all__ = ["POLICIES", "Policy", "PolicyOptions", "make_policy", "policies_for"]
