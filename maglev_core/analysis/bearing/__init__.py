"""Linear analysis of the Xu 2017 bearing with python-control and scipy.

Modules, one concept each:

``loops``        closed loops (continuous / sampled as the kernel runs), the named models
``frequency``    frequency responses of the loop's blocks, loop gain, current sensitivity
``ranges``       stable ranges of k_g (Fig. 4: 0 … 934) and k_rc
``root_locus``   k_g locus data
``attenuation``  M_x (eq. 11) and the regeneration spectrum
``margins``      gain/phase margins, sensitivity peak, ISO 14839-3 zone
``speed_sweep``  rotor speeds at which the repetitive controller as set is stable
``verdict``      the one stability verdict (dashboard badge, scenario report, ``maglev analyze``)
``report``       the ``maglev analyze`` report
``plots``        PNG figures (``--plots DIR``)
"""
