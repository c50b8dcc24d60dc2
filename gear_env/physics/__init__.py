"""The batched physics core: element-wise equations and one RK4 integrator.

Every function works on scalars and on NumPy arrays with a leading batch
axis; the environments, the simulations and the tests all call these, so
each equation exists once.
"""
