"""Markers of the plotting tests."""


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "examples: runs a gallery script end to end (about 10 s each); deselect with -m 'not examples'")
