"""Built-in strategies; importing this package registers each of them."""

from . import pseudo_inverse, zielinska_trojnecki  # noqa: F401
