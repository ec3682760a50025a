"""Recorders that turn simulator runs into field documents (docs/reference/spec.md §6.2).

Each simulator has its own module, imported only when asked for, so that
``import jumpcheck`` never imports a simulator:

- :mod:`jumpcheck.adapters.mujoco` (``pip install "jumpcheck[mujoco]"``):
  :class:`~jumpcheck.adapters.mujoco.ChainRecorder` records a chain of MuJoCo
  bodies frame by frame; :func:`~jumpcheck.adapters.mujoco.replay` turns a saved
  ``mujoco.rollout`` state array into a field document.
- :mod:`jumpcheck.adapters.elastica` (``pip install "jumpcheck[elastica]"``):
  :class:`~jumpcheck.adapters.elastica.FieldCallback`, a PyElastica callback for
  ``collect_diagnostics(rod)``.

Both give ``document(**extra)`` (the field-document tree: a dict of numpy
arrays, ready for :func:`jumpcheck.documents.parse` and :func:`jumpcheck.check`)
and ``save(path, **extra)`` (JSON, or NPZ for a ``.npz`` path).
"""

__all__: list[str] = []
