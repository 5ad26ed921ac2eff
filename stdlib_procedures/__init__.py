"""inertest standard library: a procedure plugin like any other (entry point ``stdlib`` in the
group ``inertest.procedures``). Importing it registers the estimators; ``PLANS`` is the folder
of its ``.itm`` plans."""

from . import accel_dynamic, accel_static, imu_accel, imu_gyro, stats, thermal  # noqa: F401  (registration)

PLANS = "plans"
