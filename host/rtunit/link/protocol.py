"""The old name of :mod:`rtunit.protocol` (the protocol is the bottom layer, below the link):
``rtunit.link.protocol`` stays importable as that very module."""

import sys

from .. import protocol as _protocol

sys.modules[__name__] = _protocol
