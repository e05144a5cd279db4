"""A sphinx-gallery image scraper for airspring's figures.

airspring draws on matplotlib's object API (a :class:`~matplotlib.figure.Figure` with an Agg
canvas, never pyplot), so sphinx-gallery's own scraper, which asks pyplot for its figures, would
see none. This one takes every new ``Figure`` an example's code block leaves in its namespace
(``fig = result.plot()``), in the order they were made, and then pyplot's figures as usual.
"""

from __future__ import annotations

from pathlib import PurePosixPath

__all__ = ["figure_scraper"]

_SEEN_KEY = "_airspring_scraped_figures"


def figure_scraper(block, block_vars, gallery_conf, **kwargs):
    """Save the figures a code block made; return the reST that shows them (sphinx-gallery's scraper API)."""
    from matplotlib.figure import Figure
    from sphinx_gallery.scrapers import figure_rst, matplotlib_scraper

    namespace = block_vars["example_globals"]
    seen = namespace.setdefault(_SEEN_KEY, [])  # the figures themselves: ids could be reused
    figures = []
    for value in list(namespace.values()):
        for fig in value if isinstance(value, (list, tuple)) else (value,):
            if isinstance(fig, Figure) and fig not in seen and fig not in figures:
                figures.append(fig)
    rst = []
    paths = block_vars["image_path_iterator"]
    for fig, path in zip(figures, paths):
        path = PurePosixPath(path)
        fig.savefig(path, dpi=100)
        seen.append(fig)
        title = fig._suptitle.get_text() if getattr(fig, "_suptitle", None) is not None else ""
        rst.append(figure_rst([path], gallery_conf["src_dir"], title))
    return "".join(rst) + matplotlib_scraper(block, block_vars, gallery_conf, **kwargs)
