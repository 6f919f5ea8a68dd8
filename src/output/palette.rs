//! Every colour the simulator draws with, and the class ids of the viewer's legend: the
//! recording and the SVG figures draw the same red and blue.

use crate::scene::Group;

/// Class id of the red particles (0 is left unused so an unset id shows as such).
pub const RED_CLASS: u16 = 1;
/// Class id of the blue particles.
pub const BLUE_CLASS: u16 = 2;
/// Class id of the halo of a particle on ∂Ω that the wall holds (F·ν > 0).
pub const SLIDING_CLASS: u16 = 3;
/// Class id of the halo of a particle on ∂Ω that nothing holds (F·ν ≤ 0).
pub const DETACHING_CLASS: u16 = 4;

/// Class id of the first species; species k has class SPECIES_CLASS + k.
pub const SPECIES_CLASS: u16 = 5;

/// The class id of species k.
pub fn species_class(k: usize) -> u16 {
    SPECIES_CLASS + k as u16
}

/// The red of the red group (the paper's figures' red).
pub const RED_RGB: [u8; 3] = [214, 39, 40];
/// The blue of the blue group.
pub const BLUE_RGB: [u8; 3] = [31, 119, 180];
/// The walls in the viewer (on its dark background).
pub const WALL_RGB: [u8; 3] = [150, 150, 150];
/// Sliding halos, and the count of particles on ∂Ω.
pub const SLIDING_RGB: [u8; 3] = [250, 200, 30];
/// Detaching halos, and the detach count.
pub const DETACHING_RGB: [u8; 3] = [60, 220, 120];
/// The energy curve.
pub const ENERGY_RGB: [u8; 3] = [255, 170, 40];
/// The attach count.
pub const ATTACHED_RGB: [u8; 3] = [80, 160, 255];
/// The largest F·ν of sliding particles.
pub const MAX_PUSH_RGB: [u8; 3] = [230, 230, 230];
/// ΔE per step.
pub const ENERGY_CHANGE_RGB: [u8; 3] = [255, 120, 80];
/// The closest pair's distance.
pub const CLOSEST_RGB: [u8; 3] = [200, 120, 255];
/// The step size.
pub const DT_RGB: [u8; 3] = [120, 255, 120];
/// Rejected attempts of the adaptive method.
pub const REJECTED_RGB: [u8; 3] = [255, 60, 60];
/// The largest step over the closest distance.
pub const STEP_OVER_CLOSEST_RGB: [u8; 3] = [255, 80, 160];
/// `--arrows`: the force F.
pub const FORCE_ARROW_RGB: [u8; 3] = [235, 235, 235];
/// `--arrows`: the projected velocity P(x, F).
pub const VELOCITY_ARROW_RGB: [u8; 3] = [0, 210, 230];
/// `--track`: trajectories and their labels.
pub const TRACK_RGB: [u8; 3] = [255, 255, 255];

/// Distinct colours for the runs of a comparison.
pub const COMPARE_COLOURS: [[u8; 3]; 6] = [
    [255, 170, 40],
    [80, 160, 255],
    [60, 220, 120],
    [230, 80, 200],
    [240, 240, 240],
    [255, 90, 70],
];

/// The walls in figures (on their white background).
pub const FIGURE_WALL: &str = "#555555";

/// Distinct colours for the curves of a figure.
pub const SERIES_COLOURS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#555555",
];

/// The class id of a colour group.
pub fn class_id(group: Group) -> u16 {
    match group {
        Group::Red => RED_CLASS,
        Group::Blue => BLUE_CLASS,
    }
}

/// The colour of a group.
pub fn group_rgb(group: Group) -> [u8; 3] {
    match group {
        Group::Red => RED_RGB,
        Group::Blue => BLUE_RGB,
    }
}

/// `#rrggbb`, for figures.
pub fn hex(rgb: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", rgb[0], rgb[1], rgb[2])
}

/// A colour for Rerun.
pub fn rerun_colour(rgb: [u8; 3]) -> rerun::Color {
    rerun::Color::from_rgb(rgb[0], rgb[1], rgb[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_draw_the_groups_in_the_viewer_colours() {
        assert_eq!(hex(group_rgb(Group::Red)), "#d62728");
        assert_eq!(hex(group_rgb(Group::Blue)), "#1f77b4");
    }
}
