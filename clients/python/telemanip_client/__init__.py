"""A Python operator client for telemanip's remote station, written from docs/PROTOCOL.md."""
from .client import OperatorClient  # noqa: F401
from .wire import Feedback, Rejected, parse_address, read_key_file  # noqa: F401
