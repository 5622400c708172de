"""Built-in strategies, one module each, and :mod:`.closed_form`, the building blocks
of closed-form rules.

Closed forms: :mod:`.zielinska_trojnacki` (the seed paper), :mod:`.pseudo_inverse`,
:mod:`.kajita_ratio`, :mod:`.smooth_transition`, :mod:`.rocker_lever`. QPs on the
contact wrench cone: :mod:`.min_norm`, :mod:`.cop_in_foot`, :mod:`.min_friction`.
They reach the registry through grfdist's own ``grfdist.strategies`` entry points, the
same way plug-ins do; importing this package imports none of them.
"""
