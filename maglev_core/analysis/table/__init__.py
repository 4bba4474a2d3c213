"""Linear analysis of the Hu 2009 table with python-control.

``loops``   per-axis plant, PID (continuous and sampled as the kernel runs it), poles, K_p–K_d map
``report``  the ``maglev analyze`` report (poles, margins, stable gain ranges per axis)
``plots``   PNG figures (``--plots DIR``)
"""
