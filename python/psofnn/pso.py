"""Helpers around pf.AdaptivePso: a tqdm progress bar driven by the per-iteration callback."""


class TqdmProgress:
    """Callback for ``AdaptivePso.minimize`` that advances a tqdm bar by one tick per iteration and
    shows the best cost so far::

        with TqdmProgress(pso_iterations) as progress:
            result = pso.minimize(f, callback=progress)

    Extra keyword arguments go to ``tqdm.tqdm`` (``desc``, ``file``, ``disable``, ...).
    """

    def __init__(self, total, desc="PSO", **tqdm_options):
        from tqdm import tqdm  # a dependency of the package, imported only when a bar is wanted

        self.bar = tqdm(total=total, desc=desc, unit="it", **tqdm_options)

    def __call__(self, progress):
        self.bar.set_postfix(best=f"{progress.best:.4g}", refresh=False)
        self.bar.update(progress.iteration - self.bar.n)
        return True

    def close(self):
        self.bar.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self.close()
