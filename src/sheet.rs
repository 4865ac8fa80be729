//! A sheet: several figure panels laid out on one canvas, with captions and headers.
//!
//! Like [`Figure`], a sheet is resolved: panels are complete figures with their places.
//! A one-panel sheet draws exactly what its figure draws.

use std::sync::Mutex;

use glam::Vec2;

use crate::display::{Color, DisplayList};
use crate::figure::{Figure, Label};
use crate::shading::{Lowered, OverlayCache, ProbeReadout};
use crate::workers::{OneThread, Workers, lock, map, one_job_each};

/// A panel and where its top-left corner sits on the sheet.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedPanel {
    /// Top-left corner on the sheet.
    pub origin: Vec2,
    /// The panel's figure (its `size` is the panel's size).
    pub figure: Figure,
}

/// Panels on one canvas.
#[derive(Clone, Debug, PartialEq)]
pub struct Sheet {
    /// Total size.
    pub size: Vec2,
    /// Background of the whole sheet; `None` is transparent.
    pub background: Option<Color>,
    /// The panels.
    pub panels: Vec<PlacedPanel>,
    /// Captions, headers and the sheet's title, in sheet coordinates.
    pub labels: Vec<Label>,
}

impl Sheet {
    /// A sheet holding one figure and nothing else.
    pub fn single(figure: Figure) -> Self {
        Self {
            size: figure.size,
            background: figure.background,
            panels: vec![PlacedPanel {
                origin: Vec2::ZERO,
                figure,
            }],
            labels: Vec::new(),
        }
    }

    /// Lowers every panel and places it; labels go on top.
    pub fn display_list(&self) -> DisplayList {
        self.lower().0
    }

    /// Lowers the sheet and returns each panel's probe readouts too.
    pub fn lower(&self) -> (DisplayList, Vec<Vec<Option<ProbeReadout>>>) {
        self.lower_with(&OneThread)
    }

    /// [`Sheet::lower`], each panel's large meshes lowered in jobs run by `workers`
    /// ([`crate::shading::lower_with`]).
    pub fn lower_with(
        &self,
        workers: &dyn Workers,
    ) -> (DisplayList, Vec<Vec<Option<ProbeReadout>>>) {
        self.assemble(self.lower_panels(workers))
    }

    /// [`Sheet::lower_with`], panel `k`'s geometric overlays kept in `caches[k]`
    /// ([`crate::shading::lower_cached`]; one cache per panel is made as needed).
    pub fn lower_cached(
        &self,
        workers: &dyn Workers,
        caches: &mut Vec<OverlayCache>,
    ) -> (DisplayList, Vec<Vec<Option<ProbeReadout>>>) {
        self.assemble(self.lower_panels_cached(workers, caches))
    }

    /// Each panel's figure lowered on its own, in order: what [`Sheet::assemble`] places.
    /// The panels are the jobs run by `workers` (each lowered on one thread), unless one
    /// panel holds most of the sheet's triangles: then each panel's large meshes are split
    /// into jobs instead. Either way the result is the same.
    pub fn lower_panels(&self, workers: &dyn Workers) -> Vec<Lowered> {
        self.lower_panels_cached(workers, &mut Vec::new())
    }

    /// [`Sheet::lower_panels`] with the caches of [`Sheet::lower_cached`].
    fn lower_panels_cached(
        &self,
        workers: &dyn Workers,
        caches: &mut Vec<OverlayCache>,
    ) -> Vec<Lowered> {
        caches.resize_with(self.panels.len(), OverlayCache::default);
        let triangles = |p: &PlacedPanel| -> usize {
            (p.figure.objects.iter())
                .map(|o| o.mesh.triangles.len())
                .sum()
        };
        if !one_job_each(workers, self.panels.iter().map(triangles)) {
            return (self.panels.iter().zip(caches))
                .map(|(p, cache)| crate::shading::lower_cached(&p.figure, workers, cache))
                .collect();
        }
        let caches: Vec<Mutex<&mut OverlayCache>> = caches.iter_mut().map(Mutex::new).collect();
        map(workers, self.panels.len(), |k| {
            let mut cache = lock(&caches[k]);
            crate::shading::lower_cached(&self.panels[k].figure, &OneThread, &mut cache)
        })
    }

    /// What [`Sheet::lower`] returns, from the panels lowered already (`lowered`, one per
    /// panel, in order).
    pub fn assemble(&self, lowered: Vec<Lowered>) -> (DisplayList, Vec<Vec<Option<ProbeReadout>>>) {
        let mut lowered = lowered.into_iter();
        if let ([panel], []) = (self.panels.as_slice(), self.labels.as_slice())
            && panel.origin == Vec2::ZERO
            && panel.figure.size == self.size
            && let Some(only) = lowered.next()
        {
            return (only.display_list, vec![only.probes]);
        }
        let mut list = DisplayList::new(self.size, self.background);
        let mut probes = Vec::with_capacity(self.panels.len());
        for (panel, lowered) in self.panels.iter().zip(lowered) {
            if panel.figure.background != self.background
                && let Some(fill) = panel.figure.background
            {
                let rect = crate::display::Path::polygon(&[
                    panel.origin,
                    panel.origin + Vec2::new(panel.figure.size.x, 0.0),
                    panel.origin + panel.figure.size,
                    panel.origin + Vec2::new(0.0, panel.figure.size.y),
                ]);
                list.path(rect, Some(fill), None);
            }
            list.append_translated(lowered.display_list, panel.origin);
            probes.push(lowered.probes);
        }
        list.shapes.extend(self.labels.iter().map(Label::to_shape));
        (list, probes)
    }
}
