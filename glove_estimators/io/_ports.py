"""Port discovery: the one serial port on which a glove of a given layout answers."""

from __future__ import annotations

from ._source import GloveDisconnected, GloveError, GloveTimeout, source_for_layout


class GlovePortError(GloveError):
    """No port, or more than one, answers as the glove: pass the port by name instead."""


def _probe(url: str, layout, timeout: float) -> str | None:
    """None if a glove of ``layout`` answers on ``url`` with a valid frame, else what happened there."""
    try:
        with source_for_layout(layout)(url, layout=layout, timeout=timeout, retries=0) as source:
            source.read(1)
    except GloveTimeout:
        return f"no valid frame within {timeout:g} s"
    except GloveDisconnected:
        return "could not be opened"
    except (GloveError, ValueError) as exc:  # a glove answered, but not as this layout's (or damaged)
        return f"{type(exc).__name__}: {str(exc).splitlines()[0]}"
    return None


def find_glove_port(layout="cyberglove_22", timeout: float = 1.0, candidates=None) -> str:
    """The one port on which a glove of ``layout`` answers its handshake and sends a valid frame.

    Each candidate is opened with the layout's source (:func:`source_for_layout`),
    with no retries, and read for one frame; for the CyberGlove III that means
    ``1eu``, ``1S`` and a frame confirmed by the next one.

    Parameters
    ----------
    layout : str or GloveLayout, default="cyberglove_22"
    timeout : float, default=1.0
        Seconds each candidate gets to answer: a silent port costs this much.
    candidates : list of str, optional
        Port URLs to try (anything ``serial.serial_for_url`` opens); default:
        every serial port ``serial.tools.list_ports`` finds.

    Returns
    -------
    str
        The port's URL.

    Raises
    ------
    GlovePortError
        No candidate answers, or more than one does; the one-line message
        lists each candidate and what it did.

    Examples
    --------
    >>> from glove_estimators.io import GloveEmulator
    >>> with GloveEmulator("cyberglove_18", time_scale=10) as glove:
    ...     find_glove_port("cyberglove_18", candidates=["socket://127.0.0.1:9", glove.url]) == glove.url
    True
    """
    if candidates is None:
        from serial.tools import list_ports  # the system's port list, read only when asked

        candidates = [port.device for port in list_ports.comports()]
    candidates = list(candidates)
    name = getattr(layout, "name", layout)
    outcomes = {url: _probe(url, layout, timeout) for url in candidates}
    answering = [url for url, outcome in outcomes.items() if outcome is None]
    if len(answering) == 1:
        return answering[0]
    listed = "; ".join(f"{url}: {outcome or 'answers'}" for url, outcome in outcomes.items()) or "no serial ports"
    if answering:
        raise GlovePortError(f"{len(answering)} ports answer as a {name} glove ({listed}); "
                             f"pass the one to use by name (--port PORT, port=)")
    raise GlovePortError(f"no port answers as a {name} glove ({listed}); check that it is connected and "
                         f"powered, or pass its port by name (--port PORT, port=)")
