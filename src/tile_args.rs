//! `--region` and `--tile`: a window of the full image, given as pixel coordinates or as strip
//! I of N (I read from a job array's variable with `env/N`).

use anyhow::Result;
use restir_gpu::Region;

/// `--region X0,Y0,X1,Y1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RegionArg(pub Region);

impl std::str::FromStr for RegionArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!(
                "`{s}` is not a region: give X0,Y0,X1,Y1, four pixel coordinates of the full \
                 image with X0 < X1 and Y0 < Y1 (X1, Y1 exclusive), e.g. 0,0,960,540"
            )
        };
        let v: Vec<u32> = s
            .split(',')
            .map(|c| c.trim().parse::<u32>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad())?;
        let [x0, y0, x1, y1] = v[..] else {
            return Err(bad());
        };
        let region = Region { x0, y0, x1, y1 };
        if region.is_empty() {
            return Err(bad());
        }
        Ok(Self(region))
    }
}

/// `--tile I/N` or `--tile env/N`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TileArg {
    /// None: read from the job scheduler's environment.
    pub index: Option<u32>,
    pub count: u32,
}

/// The environment variables `--tile env/N` reads, in order.
pub const TILE_INDEX_VARIABLES: [&str; 2] = ["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"];

impl std::str::FromStr for TileArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!(
                "`{s}` is not a tile: give I/N (strip I, from 0, of N) or env/N (I from \
                 SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX), e.g. 0/4 or env/4"
            )
        };
        let (index, count) = s.split_once('/').ok_or_else(bad)?;
        let count: u32 = count.trim().parse().map_err(|_| bad())?;
        if count == 0 {
            return Err(format!("`{s}`: the number of tiles must be at least 1"));
        }
        let index = match index.trim() {
            "env" => None,
            i => {
                let i: u32 = i.parse().map_err(|_| bad())?;
                if i >= count {
                    return Err(format!(
                        "`{s}`: tile {i} does not exist, the tiles of a split into {count} are \
                         0 to {}",
                        count - 1
                    ));
                }
                Some(i)
            }
        };
        Ok(Self { index, count })
    }
}

impl TileArg {
    /// The strip of a `width` x `height` image this tile is, its index read through `env`
    /// where it comes from the environment.
    pub fn region(
        &self,
        width: u32,
        height: u32,
        env: &dyn Fn(&str) -> Option<String>,
    ) -> Result<Region> {
        let n = self.count;
        let index = match self.index {
            Some(i) => i,
            None => {
                let (name, value) = TILE_INDEX_VARIABLES
                    .iter()
                    .find_map(|name| env(name).map(|v| (*name, v)))
                    .ok_or_else(|| {
                        anyhow::anyhow!(
                            "--tile env/{n}: neither SLURM_ARRAY_TASK_ID nor \
                             JOB_COMPLETION_INDEX is set. Run it as a task of a Slurm array \
                             job (sbatch --array=0-{}) or of a Kubernetes Indexed Job, or give \
                             the index: --tile 0/{n}",
                            n - 1
                        )
                    })?;
                let i: u32 = value.trim().parse().map_err(|_| {
                    anyhow::anyhow!("--tile env/{n}: {name}={value:?} is not a tile index")
                })?;
                anyhow::ensure!(
                    i < n,
                    "--tile env/{n}: {name}={i}, but the tiles of a {n}-way split are 0 to {}: \
                     submit the array as --array=0-{}",
                    n - 1,
                    n - 1
                );
                i
            }
        };
        anyhow::ensure!(
            n <= height,
            "--tile {index}/{n}: a {height}-row image cannot be split into {n} strips"
        );
        Ok(Region::strip(width, height, index, n))
    }
}
