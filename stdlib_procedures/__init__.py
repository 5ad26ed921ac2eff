"""inertest standard library: estimators (registered on import) and plans (``plans/*.itm``)."""

from . import accel_static, imu_accel, imu_gyro, stats, thermal  # noqa: F401  (registration)
