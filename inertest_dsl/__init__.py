"""inertest: a declarative test-method language and interpreter for inertial instruments."""

__version__ = "0.1.0"
