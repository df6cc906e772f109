"""Views: the figures and HTML pages of the analyses (matplotlib, self-contained HTML). Above
:mod:`impact.analysis`: a view draws an analysis' result; an analysis result's ``.plot()`` hands
itself to its view."""
