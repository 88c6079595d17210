"""The explorer's page: its controls, its plots and what a change does (Bokeh).

:class:`Explorer` builds one page (a Bokeh ``Document``) per browser session:
the controls on the left, delta(t) and the load above, the porosity, stress
and pressure profiles and the deforming sample below, with a time slider and
a play button. A change of a control asks :func:`~poromech.explore.controls.outcome`
for the run (solved once per set of values) and sends all its output times to
the browser at once (:func:`frames_sources`); the browser draws from it by itself
(:mod:`~poromech.explore.scripts`): the time slider picks an output time with
no call back to the server, so it follows the mouse. A run the library
refuses, or that fails, shows the library's message in the page.

Every model and data source carries a ``name`` (``"frames"``, ``"message"``,
``"readout"``, ``"time"``, ...) so a test, or a script in the browser, can
find it.
"""

from __future__ import annotations

import html
import math
from functools import partial

import numpy as np
from bokeh.layouts import column, row
from bokeh.models import (
    ColorBar,
    ColumnDataSource,
    CustomJS,
    CustomJSTickFormatter,
    Div,
    LinearColorMapper,
    Range1d,
    Select,
    Slider,
    Span,
    Switch,
    Toggle,
)
from bokeh.palettes import Category10_10, Cividis256, Viridis256
from bokeh.plotting import figure

from poromech.explore import controls as ctl
from poromech.explore import scripts, views
from poromech.explore.runs import Runs
from poromech.models import MODELS
from poromech.plot.style import model_style, palette

__all__ = ["PLAY_INTERVAL_MS", "Explorer", "frames_sources", "make_document"]

#: The porosity's colour map in each palette of poromech.plot (viridis, cividis).
COLOR_MAPS = {"viridis": Viridis256, "cividis": Cividis256}

#: Time between two frames of the play button [ms].
PLAY_INTERVAL_MS = 120
#: Size of each plot [px]: the page fits a 1400-px window (the controls and three profiles).
PLOT_WIDTH, PLOT_HEIGHT = 340, 240
#: Colour of the initial and final profiles drawn behind the current one.
REFERENCE_COLORS = ("#cccccc", "#8c8c8c")

#: The columns of the frames: one row per output time (views.columns).
SERIES_COLUMNS = ("t", "delta", "load", "edge", "readout")
#: One row of n points per output time, sent flat (n = their length over the times').
PROFILE_COLUMNS = ("X", "phi", "sigma", "p", "left", "right")

#: The sample's title for each body (:attr:`~poromech.explore.controls.Loading.body`).
SAMPLE_TITLES = {
    "slab": "the sample: porosity (colour), material lines (white), free edge x = δ (orange), "
    "wall x = L (dashed: permeable, solid: sealed)",
    "disc": "the disc along its radius, centre at 0: porosity (colour), material lines "
    "(white), drained side r = r_B (orange), its reference radius b (black)",
    "sphere": "the sphere along its radius, centre at 0: porosity (colour), material lines "
    "(white), drained surface r = r_B (orange), its reference radius b (black)",
}

_ERROR_STYLE = {
    "color": "#8b0000",
    "background-color": "#fff0f0",
    "border": "1px solid #d9a0a0",
    "padding": "6px 10px",
    "border-radius": "4px",
}


def frames_sources(f: views.Frames | None) -> tuple[dict, dict, dict]:
    """The columns of the three sources a run is sent in (:func:`views.columns`): per output
    time, per point (flat: row k of n points is output time k) and per material line (flat);
    empty for no run."""
    if f is None:
        return {k: [] for k in SERIES_COLUMNS}, {k: [] for k in PROFILE_COLUMNS}, {"x": []}
    data = views.columns(f)
    series = {k: data[k] for k in SERIES_COLUMNS}
    points = {k: np.ravel(data[k]) for k in PROFILE_COLUMNS}
    return series, points, {"x": np.ravel(data["material"])}


#: matplotlib's "tab:" colours (Tableau 10) are D3's Category10, in the same order.
_TABLEAU = dict(
    zip(
        ("blue", "orange", "green", "red", "purple", "brown", "pink", "gray", "olive", "cyan"),
        Category10_10,
        strict=True,
    )
)


def _hex(color: str) -> str:
    """A colour of poromech.plot's palettes as Bokeh takes it ("tab:blue" or "#0072B2"), without
    importing matplotlib."""
    return _TABLEAU[color[4:]] if color.startswith("tab:") else color.lower()


def _text_line(name: str, size: int = 10):
    """A line of text drawn on a canvas (a plot with only a title): a change redraws only it,
    where a Div's change lays out the whole page again (about 20-30 ms in a browser)."""
    fig = figure(
        width=3 * PLOT_WIDTH,
        height=size * 2 + 8,
        tools="",
        toolbar_location=None,
        min_border=0,
        outline_line_color=None,
        x_range=(0.0, 1.0),
        y_range=(0.0, 1.0),
    )
    fig.axis.visible = False
    fig.grid.visible = False
    fig.line([], [])  # a plot needs a renderer
    fig.title.update(text="", name=name, text_font_size=f"{size}pt", text_font_style="normal")
    return fig


def _slider(spec: ctl.Slider, name: str, value: float | None = None) -> Slider:
    return Slider(
        title=spec.title,
        start=spec.start,
        end=spec.end,
        step=spec.step,
        value=spec.value if value is None else value,
        name=name,
        width=280,
    )


class Explorer:
    """One page of the explorer, in a Bokeh ``Document``.

    Parameters
    ----------
    doc : bokeh.document.Document
        The session's document; the page is added to it.
    start : Controls, optional
        The control values shown first.
    defer : bool
        Solve the first run on the document's next tick instead of now (the server: the page
        is sent first, and the run follows while the browser loads it).
    runs : Runs, optional
        Where the page's solves run (the server's, shared by its pages: off its event loop,
        the latest request of a page winning). Without it each solve runs in the call that
        asks for it (a script, a test).
    """

    def __init__(
        self,
        doc,
        start: ctl.Controls | None = None,
        defer: bool = False,
        runs: Runs | None = None,
    ):
        self.doc = doc
        self.controls = start or ctl.Controls()
        self.frames: views.Frames | None = None
        self.outcome: ctl.Outcome | None = None
        self.runs = runs
        self._served = doc.session_context is not None
        self._pending = False
        self._syncing = False
        self._player = None
        self._build_controls()
        self._build_plots()
        self._draw_in_browser()
        doc.title = "poromech explore"
        doc.add_root(self.layout)  # last: the document indexes its models once
        if defer:  # the first run on the next tick: solved while the browser loads BokehJS
            self._schedule()
        else:
            self.refresh()

    # --- the page -----------------------------------------------------------------------------

    def _build_controls(self) -> None:
        c = self.controls
        spec = ctl.LOADINGS[c.loading]
        self.model = Select(
            title="model", value=c.model, options=list(MODELS), name="model", width=280
        )
        self.phi0 = _slider(ctl.PHI0, "phi0", c.phi0)
        self.loading = Select(
            title="loading",
            value=c.loading,
            options=[(name, s.label) for name, s in ctl.LOADINGS.items()],
            name="loading",
            width=280,
        )
        self.level = _slider(spec.level, "level", c.level)
        ts = spec.timescale or next(s.timescale for s in ctl.LOADINGS.values() if s.timescale)
        self.timescale = _slider(ts, "timescale", None if math.isnan(c.timescale) else c.timescale)
        self.timescale.visible = spec.timescale is not None
        self.drainage = Select(
            title="drainage",
            value=c.drainage,
            options=list(ctl.DRAINAGE_LABELS.items()),
            name="drainage",
            width=280,
            disabled=not spec.drained,
        )
        self.duration = _slider(ctl.DURATION, "duration", c.duration)
        # an index into the output times, shown as the time t/T_pe it stands for
        self.time = Slider(
            title=views.AXES["t"], start=0, end=1, step=1, value=1, name="time", width=560
        )
        self.play = Toggle(label="▶ play", active=False, name="play", width=90)
        self.colorblind = Switch(active=False, name="colorblind")
        self.message = Div(text="", name="message", width=3 * PLOT_WIDTH)
        self.title_line = _text_line("title", 12)
        self.readout_line = _text_line("readout")
        self.title = self.title_line.title  # drawn on a canvas: no page layout on a change
        self.readout = self.readout_line.title
        for widget in (
            self.model,
            self.phi0,
            self.level,
            self.timescale,
            self.drainage,
            self.duration,
        ):
            widget.on_change("value", self._on_control)
        self.loading.on_change("value", self._on_loading)
        self.colorblind.on_change("active", self._on_palette)
        self.play.on_change("active", self._on_play)

    def _time_format(self) -> None:
        self.time.format = CustomJSTickFormatter(
            args={"source": self.frames_data},
            code="const t = source.data.t[Math.min(tick, source.data.t.length - 1)];"
            " return t === undefined ? '' : t.toPrecision(3);",
        )

    def _figure(self, name: str, x_label: str, y_label: str, **options):
        options = {"width": PLOT_WIDTH, "height": PLOT_HEIGHT, **options}
        fig = figure(
            name=name,
            x_axis_label=x_label,
            y_axis_label=y_label,
            tools="",  # none: the page has no toolbar (and a session's document is smaller)
            toolbar_location=None,
            **options,
        )
        fig.title.text_font_size = "10pt"
        return fig

    def _build_plots(self) -> None:
        a = views.AXES
        series, points, lines = frames_sources(None)
        self.frames_data = ColumnDataSource(series, name="frames")
        self.points_data = ColumnDataSource(points, name="frame_points")
        self.lines_data = ColumnDataSource(lines, name="frame_lines")
        self.profile_data = ColumnDataSource(
            {"X": [], "phi": [], "sigma": [], "p": []}, name="profile"
        )
        self.first_data = ColumnDataSource({"X": [], "phi": [], "sigma": [], "p": []})
        self.last_data = ColumnDataSource({"X": [], "phi": [], "sigma": [], "p": []})
        self.cells_data = ColumnDataSource({"left": [], "right": [], "phi": []}, name="cells")
        self.material_data = ColumnDataSource({"x": []}, name="material")
        self._time_format()

        self.delta_fig = self._figure("delta_plot", a["t"], a["delta"])
        self.load_fig = self._figure("load_plot", a["t"], a["load"])
        self.lines = []
        self.now = []
        for fig, key in ((self.delta_fig, "delta"), (self.load_fig, "load")):
            self.lines.append(fig.line("t", key, source=self.frames_data, line_width=2))
            span = Span(dimension="height", location=0.0, line_dash="dotted", line_color="black")
            fig.add_layout(span)
            self.now.append(span)

        self.profile_figs = {}
        self.ranges = {}
        for key in ("phi", "sigma", "p"):
            self.ranges[key] = Range1d(0.0, 1.0)
            fig = self._figure(
                f"{key}_plot", a["X"], a[key], x_range=(0.0, 1.0), y_range=self.ranges[key]
            )
            fig.line("X", key, source=self.first_data, color=REFERENCE_COLORS[0], line_width=1)
            fig.line("X", key, source=self.last_data, color=REFERENCE_COLORS[1], line_width=1)
            self.lines.append(fig.line("X", key, source=self.profile_data, line_width=2))
            self.profile_figs[key] = fig

        self.colors = LinearColorMapper(palette=Viridis256, low=0.0, high=1.0)  # paper's
        sample = self._figure(
            "sample_plot",
            a["x"],
            "",
            x_range=(-0.06, 1.12),
            y_range=(-0.25, 1.25),
            width=3 * PLOT_WIDTH,
        )
        sample.title.text = SAMPLE_TITLES["slab"]
        sample.yaxis.visible = False
        sample.ygrid.visible = False
        sample.quad(
            left="left",
            right="right",
            bottom=0.0,
            top=1.0,
            source=self.cells_data,
            fill_color={"field": "phi", "transform": self.colors},
            line_color={"field": "phi", "transform": self.colors},  # no seams between strips
        )
        sample.segment(
            x0="x",
            x1="x",
            y0=0.0,
            y1=1.0,
            source=self.material_data,
            line_color="white",
            line_alpha=0.85,
            line_width=1,
        )
        for y in (0.0, 1.0):  # the rigid, impermeable side walls
            sample.line([-0.06, 1.06], [y, y], line_color="#404040", line_width=4)
        # the wall at x = L: dashed where it lets the fluid through, solid where it is sealed
        self.wall = sample.line([1.0, 1.0], [-0.1, 1.1], line_color="black", line_width=5)
        self.edge = Span(
            dimension="height",
            location=0.0,
            line_color=_hex(palette().edge),
            line_width=3,
            line_dash="dashed",
        )
        sample.add_layout(self.edge)
        sample.add_layout(ColorBar(color_mapper=self.colors, title=a["phi"], width=10), "right")
        self.sample_fig = sample

        controls = column(
            Div(text="<h2 style='margin:0'>poromech explore</h2>"),
            self.model,
            self.phi0,
            self.loading,
            self.level,
            self.timescale,
            self.drainage,
            self.duration,
            row(self.colorblind, Div(text="colour-blind-safe colours")),
            width=300,
        )
        plots = column(
            self.title_line,
            self.message,
            row(self.delta_fig, self.load_fig),
            row(self.play, self.time),
            self.readout_line,
            row(*self.profile_figs.values()),
            self.sample_fig,
        )
        self.layout = row(controls, plots, name="explorer")

    # --- what a change does -------------------------------------------------------------------

    def read_controls(self) -> ctl.Controls:
        """The control values shown on the page."""
        spec = ctl.LOADINGS[self.loading.value]
        return ctl.Controls(
            model=self.model.value,
            phi0=self.phi0.value,
            loading=self.loading.value,
            level=self.level.value,
            drainage=self.drainage.value,
            timescale=self.timescale.value if spec.timescale else None,
            duration=self.duration.value,
        )

    def _on_control(self, attr, old, new) -> None:
        self._schedule()

    def _on_loading(self, attr, old, new) -> None:
        if self._syncing:  # refresh putting back the shown run's loading: nothing to reset
            return
        if new not in ctl.LOADINGS:  # not one of the page's options: a forged message
            self.loading.value = old if old in ctl.LOADINGS else self.controls.loading
            return
        spec = ctl.LOADINGS[new]
        for slider, s in ((self.level, spec.level), (self.timescale, spec.timescale)):
            if s is not None:
                slider.update(title=s.title, start=s.start, end=s.end, step=s.step, value=s.value)
        self.timescale.visible = spec.timescale is not None
        self.drainage.disabled = not spec.drained
        self._schedule()

    def _schedule(self) -> None:
        """Redraw on the next tick, once for all the changes that came in meanwhile (none
        for the values :meth:`refresh` puts back itself)."""
        if self._pending or self._syncing:
            return
        self._pending = True
        self.doc.add_next_tick_callback(self.refresh)

    def refresh(self) -> None:
        """Solve for the page's control values (or take the cached run) and redraw.

        A select's value that is not one of its options (a forged websocket message) is put
        back to the last valid one; slider values are held within their ranges
        (:meth:`~poromech.explore.controls.Slider.clamp`) and put back on the page so."""
        self._pending = False
        try:
            controls = self.read_controls()
        except ValueError:  # an unknown model, loading or drainage: keep the last valid
            controls = self.controls
        self.controls = controls
        shown = (
            (self.model, controls.model),
            (self.drainage, controls.drainage),
            (self.loading, controls.loading),
            (self.phi0, controls.phi0),  # the clamped values
            (self.level, controls.level),
            (self.duration, controls.duration),
        )
        self._syncing = True  # (putting them back is no change to run again for)
        try:
            for widget, value in shown:
                if widget.value != value:
                    widget.value = value
        finally:
            self._syncing = False
        if self.runs is None:
            self.show(ctl.outcome(controls))
        else:  # solved off the event loop; a later change replaces this request
            self.runs.request(self, controls, self._deliver)

    @property
    def closed(self) -> bool:
        """Whether the page's session has ended (the browser closed it, or it expired)."""
        return self._served and self.doc.session_context is None

    def _deliver(self, result: ctl.Outcome) -> None:
        """Hand a solve's result to the document's next tick (called on the solving thread)."""
        if self.closed:
            return
        try:
            self.doc.add_next_tick_callback(partial(self._arrive, result))
        except Exception:  # the session ended between the check and the call: nothing to show
            if not self.closed:
                raise

    def _arrive(self, result: ctl.Outcome) -> None:
        """Show a solve's result, unless the page has asked for other values since."""
        if not self.closed and result.controls == self.controls:
            self.show(result)

    def show(self, result: ctl.Outcome) -> None:
        """Draw a run, or its message and what it computed before it failed."""
        self.outcome = result
        spec = ctl.LOADINGS[result.controls.loading]
        self.title.text = f"{result.controls.describe()}: {result.describe()}"
        body = spec.body
        self.load_fig.yaxis.axis_label = views.axis(spec.series, body)
        self.delta_fig.yaxis.axis_label = views.axis("delta", body)
        for key, fig in self.profile_figs.items():
            fig.xaxis.axis_label = views.axis("X", body)
            fig.yaxis.axis_label = views.axis(key, body)
        self.sample_fig.xaxis.axis_label = views.axis("x", body)
        self.sample_fig.title.text = SAMPLE_TITLES[body]
        sealed = spec.drained and result.controls.drainage == "piston"
        self.wall.glyph.line_dash = "solid" if sealed else "dashed"
        if result.ok:
            self.message.update(text="", visible=False)
        else:
            kept = "" if result.solution is None else " The plots show the run until then."
            self.message.update(
                text=f"<b>This run failed:</b> {html.escape(result.message)}{kept}",
                styles=_ERROR_STYLE,
                visible=True,
            )
        if result.solution is None:
            self.frames = None
            self._send(None)
            return
        f = self.frames = views.frames(result.solution, spec.series)
        self._color()
        self._send(f)
        last = f.size - 1
        k = last if self.time.value >= self.time.end else min(self.time.value, last)
        self.time.update(end=max(last, 1), value=k)

    @property
    def palette(self) -> str:
        """The palette of poromech.plot the page is drawn in: "paper" or "colorblind"."""
        return "colorblind" if self.colorblind.active else "paper"

    def _on_palette(self, attr, old, new) -> None:
        self._color()

    def _color(self) -> None:
        """Colour the lines by the model, the edge and the porosity in the page's palette."""
        colors = palette(self.palette)
        self.colors.palette = COLOR_MAPS[colors.porosity_cmap]
        self.edge.line_color = _hex(colors.edge)
        if self.outcome is None or self.outcome.solution is None:
            return
        solved = self.outcome.solution  # (a radial body's run does not carry its model)
        the_model = getattr(solved, "model", None) or ctl.setup(self.outcome.controls).model
        color = _hex(model_style(the_model, self.palette)["color"])
        for line in self.lines:
            line.glyph.line_color = color

    def _send(self, f: views.Frames | None) -> None:
        """Send a run's frames; the browser redraws the time shown when the last arrives."""
        series, points, lines = frames_sources(f)
        self.points_data.data = points
        self.lines_data.data = lines
        self.frames_data.data = series

    def _draw_in_browser(self) -> None:
        """What the browser draws from a run by itself (:mod:`~poromech.explore.scripts`)."""
        common = {"frames": self.frames_data, "points": self.points_data}
        run = CustomJS(
            args={
                **common,
                "first": self.first_data,
                "last": self.last_data,
                "ranges": self.ranges,
                "colors": self.colors,
            },
            code=scripts.SHOW_RUN,
        )
        time = CustomJS(
            args={
                **common,
                "lines": self.lines_data,
                "time": self.time,
                "profile": self.profile_data,
                "cells": self.cells_data,
                "material": self.material_data,
                "edge": self.edge,
                "now": self.now,
                "readout": self.readout,
            },
            code=scripts.SHOW_TIME,
        )
        self.frames_data.js_on_change("data", run, time)  # the last source of a run sent
        self.time.js_on_change("value", time)
        self.doc.js_on_event("document_ready", run, time)

    def _on_play(self, attr, old, playing: bool) -> None:
        if playing:
            if self.time.value >= self.time.end:
                self.time.value = 0
            self.play.label = "❚❚ pause"
            self._player = self.doc.add_periodic_callback(self.advance, PLAY_INTERVAL_MS)
        else:
            self.play.label = "▶ play"
            if self._player is not None:
                self.doc.remove_periodic_callback(self._player)
                self._player = None

    def advance(self) -> None:
        """The next frame of the play button; it stops at the last."""
        if self.time.value >= self.time.end:
            self.play.active = False
            return
        self.time.value = self.time.value + 1


def make_document(doc, runs: Runs | None = None) -> Explorer:
    """Build the explorer's page in a Bokeh document (the server calls this per session, with
    its shared :class:`~poromech.explore.runs.Runs`)."""
    return Explorer(doc, defer=True, runs=runs)
