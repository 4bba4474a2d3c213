"""Maglev Lab dashboard (viser). The only package that imports viser.

Layout: ``server`` starts viser and wires the parts; ``dashboard`` builds one view per
system; ``sim_thread`` owns the simulator and writes every scene/plot handle at ~30 Hz;
``panels`` derives the controls from each system's ``SPACE``; ``scene_*`` hold the 3D
meshes; ``plots`` the uPlot charts; ``buffer`` the recorded traces (CSV export).
"""
