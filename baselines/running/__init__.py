"""Running policies on the protocol: episodes, backends, commands, records, reports, figures.

The episode loop (:mod:`.protocol`), its backends (:mod:`.engine`), the commands ``evaluate``,
``compare``, ``sweep`` and ``manoeuvres``. It imports :mod:`baselines.common` and
:mod:`baselines.controllers`, never :mod:`baselines.learning`.
"""
