//! The neighbour pass on the GPU (the host side of
//! `shaders/neighbours_*.wgsl` and the counting sort): the bounding box, the
//! grid it sizes, and the build.

use super::*;

impl GpuBackend {
    /// The bounding box of the positions; a non-finite position is a
    /// divergence of this step.
    pub(super) fn measure_bounds(&mut self) -> Result<Aabb, GpuError> {
        self.write_params();
        self.reset_stats(stat::MIN..stat::LEN);
        self.run(&[&self.pipelines.bounds], self.n)?;
        let s = self.read_stats()?;
        if s[stat::BAD_POSITION] != u32::MAX {
            let id = s[stat::BAD_POSITION];
            return Err(self.diverged(
                id,
                DivergenceReason::NonFinite {
                    quantity: "position",
                },
            ));
        }
        let v = |k: usize| stat::unordered(s[k]);
        Ok(Aabb {
            min: Vec3::new(v(stat::MIN), v(stat::MIN + 1), v(stat::MIN + 2)),
            max: Vec3::new(v(stat::MAX), v(stat::MAX + 1), v(stat::MAX + 2)),
        })
    }

    /// Grows the cell buffers to `cells` cells (and their slots).
    fn ensure_cells(&mut self, cells: usize) -> Result<(), GpuError> {
        SortKernels::check(&self.gpu, self.n, cells)?;
        let slots = self.params.slots as usize;
        if self.kind == StructureKind::Buckets {
            self.gpu.check_size("bucket slots", cells * slots, 4)?;
        }
        if cells + 1 > self.cells_capacity {
            let capacity = (cells + 1).max(self.cells_capacity * 3 / 2);
            self.cell_start = buffer(&self.gpu, "cell start", capacity * 4);
            self.cursor = buffer(&self.gpu, "cursor", capacity * 4);
            if self.kind == StructureKind::Buckets {
                self.slots = buffer(&self.gpu, "slots", capacity * slots * 4);
            }
            self.cells_capacity = capacity;
        }
        Ok(())
    }

    /// Fits the structure to the particles: cell geometry from the bounding
    /// box (the CPU layouts' own functions), and for the sliced grid the
    /// slices' boxes and offsets on the GPU. Returns the cell count.
    fn fit(&mut self, aabb: &Aabb) -> Result<usize, GpuError> {
        let h = self.setup.h;
        let geometry = |p: &mut Params, g: CellGeometry, dims: [i32; 3]| {
            p.origin = g.origin.to_array();
            p.cell = g.cell;
            p.inv_cell = g.inv_cell;
            p.dims = dims;
        };
        let cells = |d: glam::IVec3| (d.x as usize) * (d.y as usize) * (d.z as usize);
        Ok(match self.kind {
            StructureKind::Compact => return Err(GpuError::NotOnGpu(self.kind)),
            StructureKind::BruteForce => 1,
            StructureKind::Uniform => {
                let (g, dims) = DenseLayout::fit_box(&UniformGridConfig::default(), aabb, h)?;
                geometry(&mut self.params, g, dims.to_array());
                cells(dims)
            }
            StructureKind::Hashed => {
                let config = HashedGridConfig::default();
                let g = HashLayout::geometry_for(&config, aabb, h);
                let [x, y, z] = config.table;
                geometry(&mut self.params, g, [x as i32, y as i32, z as i32]);
                (x * y * z) as usize
            }
            StructureKind::Buckets => {
                let (g, dims) = Buckets::fit_box(&BucketsConfig::default(), aabb, h)?;
                geometry(&mut self.params, g, dims.to_array());
                cells(dims)
            }
            StructureKind::Sliced => {
                let config = SlicedGridConfig::default();
                let (g, count) = SliceLayout::fit_box(&config, aabb, h)?;
                geometry(&mut self.params, g, [0; 3]);
                self.params.slice_count = count as u32;
                ScanKernels::check(&self.gpu, "slices", count + 1)?;
                if count + 1 > self.slice_capacity {
                    let capacity = (count + 1).max(self.slice_capacity * 3 / 2);
                    self.slice_bounds = buffer(&self.gpu, "slice bounds", capacity * 16);
                    self.slice_offsets = buffer(&self.gpu, "slice offsets", capacity * 4);
                    self.slice_capacity = capacity;
                }
                let empty: Vec<i32> = (0..count)
                    .flat_map(|_| [i32::MAX, i32::MIN, i32::MAX, i32::MIN])
                    .collect();
                self.gpu
                    .queue()
                    .write_buffer(&self.slice_bounds, 0, bytemuck::cast_slice(&empty));
                self.write_params();
                let mut encoder = self.encoder();
                let p = &self.pipelines;
                self.dispatch(&mut encoder, &p.slice_bounds, self.n);
                self.dispatch(&mut encoder, &p.slice_sizes, count + 1);
                let _ = self
                    .scan
                    .encode(&self.gpu, &mut encoder, &self.slice_offsets, count + 1);
                self.gpu.queue().submit([encoder.finish()]);
                let offsets = self.gpu.read(&self.slice_offsets, count + 1)?;
                let total = offsets.last().copied().unwrap_or(0) as u64;
                SliceLayout::check_total(&config, total)?;
                total as usize
            }
        })
    }

    /// The neighbour pass: fit the structure, sort the particles by cell
    /// and reorder every particle array; buckets then fill their slots.
    pub(super) fn build(&mut self) -> Result<(), GpuError> {
        // Reordering keeps the set of positions, so the box stays valid
        // until the particles move.
        let aabb = match self.aabb {
            Some(a) => a,
            None => {
                let a = self.measure_bounds()?;
                self.aabb = Some(a);
                a
            }
        };
        if self.kind == StructureKind::BruteForce {
            // Every particle is every query's candidate: nothing to sort
            // (and one cell of all particles would make the per-cell sort
            // quadratic).
            self.write_params();
            return Ok(());
        }
        let cells = self.fit(&aabb)?;
        self.ensure_cells(cells)?;
        self.params.cells = cells as u32;
        self.write_params();
        let n = self.n;
        let mut encoder = self.encoder();
        let p = &self.pipelines;
        let s = &self.state;
        self.dispatch(&mut encoder, &p.cell_keys, n);
        let buffers = SortBuffers {
            keys: &s.keys,
            counts: &self.cell_start,
            cursor: &self.cursor,
            order: &s.order,
            // Free while the neighbours are built: the density pass
            // computes it afresh.
            scratch: &s.inv_kappa,
        };
        self.sort.encode(&self.gpu, &mut encoder, buffers, n, cells);
        // Gather into scratch (acc for vectors, keys for words) and copy back.
        let targets = [
            (&s.pos, 16),
            (&s.vel, 16),
            (&s.half, 16),
            (&s.phase, 4),
            (&s.ids, 4),
            (&s.rho_offset, 4),
        ];
        for (kernel, (target, size)) in p.gather.iter().zip(targets) {
            self.dispatch(&mut encoder, kernel, n);
            let scratch = if size == 16 { &s.acc } else { &s.keys };
            encoder.copy_buffer_to_buffer(scratch, 0, target, 0, (n * size) as u64);
        }
        if self.kind == StructureKind::Buckets {
            let initial = stat::initial();
            self.gpu.queue().write_buffer(
                &self.stats,
                (stat::DROPPED * 4) as u64,
                bytemuck::bytes_of(&initial[stat::DROPPED]),
            );
            self.dispatch(&mut encoder, &p.fill_slots, cells);
        }
        self.gpu.queue().submit([encoder.finish()]);
        if self.kind == StructureKind::Buckets {
            self.dropped = self.read_stats()?[stat::DROPPED] as usize;
        } else {
            self.gpu.wait()?;
        }
        Ok(())
    }
}
