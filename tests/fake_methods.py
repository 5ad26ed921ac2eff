"""The method header the fake-rig tests share: an AK-10 on a dividing head, a chamber, a meter."""

from __future__ import annotations


def fake_rig_header(title: str) -> str:
    """Header, DUT and rig blocks of a fake-rig test method titled ``title``."""
    return f'''method "{title}"
version 1.0.0
purpose "fake rig"

dut accelerometer {{
  model "AK-10"
  serial required
}}

rig {{
  head    : dividing_head(axes: 1, spindle: horizontal)
  chamber : climatic_chamber
  meter   : voltmeter
}}
'''
