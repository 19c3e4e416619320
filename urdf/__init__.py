"""Bundled robot descriptions (URDF files shipped with the package).

Only data lives here; :mod:`robot.catalog` resolves names such as ``bauer2015`` to these files.
"""
