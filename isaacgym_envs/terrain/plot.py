"""A top view of a `task.terrain` map: colour = ground height, each column labelled with its type.

    python -m isaacgym_envs.terrain.plot out=docs/images/terrain_mixed.png
    python -m isaacgym_envs.terrain.plot out=rough.png type=rough

The other arguments are `task.terrain` fields as KEY=VALUE (YAML values: `numTerrains=10`,
`terrainProportions=[...]`); the default is the mixed map of IsaacGymEnvs' AnymalTerrain.yaml. It draws the heights
`map_heights` gives, which are the compiled heightfield's (tests/test_terrain_maps.py checks that).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import yaml

from isaacgym_envs.config import TerrainConfig
from isaacgym_envs.terrain.maps import column_types, map_heights, map_layout
from isaacgym_envs.utils.errors import ConfigError

LABELS = {"smooth_slope": "smooth slope", "rough_slope": "rough slope", "stairs_up": "stairs up",
          "stairs_down": "stairs down", "discrete": "discrete", "stepping_stones": "stepping stones", "rough": "rough"}


def plot_map(cfg: TerrainConfig, out: Path, clip: float = 2.0) -> Path:
    """Write the map's picture to `out` (PNG). Heights are shown clipped to ±`clip` m (stepping stones' holes are
    10 m deep)."""
    from matplotlib.figure import Figure  # no pyplot: no global backend or figure state

    heights = map_heights(cfg)
    layout = map_layout(cfg)
    extent_x, extent_y = layout.extent
    x0, y0 = -extent_x / 2, -extent_y / 2
    width = 12.0
    figure = Figure(figsize=(width, width * extent_y / extent_x + 1.8), dpi=110)
    axes = figure.add_subplot()
    image = axes.imshow(np.clip(heights, -clip, clip), origin="lower", cmap="terrain", vmin=-clip, vmax=clip,
                        extent=(x0, x0 + extent_x, y0, y0 + extent_y), interpolation="nearest")
    tile_x, tile_y = layout.tile_size
    first_x, first_y = x0 + layout.border, y0 + layout.border
    for column, (name, pit) in enumerate(column_types(cfg)):
        label = LABELS[name] + (" (pit)" if pit else " (hill)" if "slope" in name else "")
        axes.text(first_x + (column + 0.5) * tile_x, first_y + layout.levels * tile_y + 0.4, label, rotation=60,
                  ha="left", va="bottom", fontsize=7)
    for level in range(layout.levels):
        axes.text(first_x - 0.4, first_y + (level + 0.5) * tile_y, str(level), ha="right", va="center", fontsize=7)
    for k in range(layout.tiles + 1):
        axes.axvline(first_x + k * tile_x, color="k", linewidth=0.3, alpha=0.4)
    for k in range(layout.levels + 1):
        axes.axhline(first_y + k * tile_y, color="k", linewidth=0.3, alpha=0.4)
    axes.set_xlabel("x (m): columns")
    axes.set_ylabel("y (m): levels, difficulty rising upwards")
    axes.set_title(f"task.terrain.type={cfg.type}: {layout.levels} levels x {layout.tiles} columns of "
                   f"{tile_x:g} x {tile_y:g} m, seed {cfg.seed}", pad=70)
    figure.colorbar(image, ax=axes, label=f"ground height (m, clipped to ±{clip:g})", shrink=0.6, pad=0.02)
    figure.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out, bbox_inches="tight")
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("fields", nargs="*", help="out=PNG (default docs/images/terrain_mixed.png), clip=M (the "
                                                  "colour scale's range is ±clip, default 2) and task.terrain fields, "
                                                  "KEY=VALUE")
    values = {"type": "mixed"}
    for item in parser.parse_args(argv).fields:
        key, _, value = item.partition("=")
        values[key] = yaml.safe_load(value)
    out = Path(str(values.pop("out", "docs/images/terrain_mixed.png")))
    clip = float(values.pop("clip", 2.0))
    try:
        cfg = TerrainConfig(**values)
    except (ConfigError, TypeError) as error:  # a bad value or an unknown key: one line
        raise SystemExit(f"error: {error}") from None
    print(f"wrote {plot_map(cfg, out, clip)}")

if __name__ == "__main__":
    main()
