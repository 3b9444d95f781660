"""Expert-labelled episodes: ``aggregate`` (one episode collected, the aggregate ``dataset.npz``)
and ``minari_demos`` (Minari datasets of the controllers, ``rn-gym demos``, read back for imitation).
"""
