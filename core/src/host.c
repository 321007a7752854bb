/* The host services table: libhda's own functions, handed to every plugin's
 * init() so that plugins never link against libhda or the executable. */
#include "hda/hda.h"
#include "internal.h"

/* One table for the whole process; it is const, so plugins cannot patch it
 * and no locking is needed. */
static const hda_host host = {
    .abi = HDA_ABI_VERSION,
    .size = sizeof(hda_host),

    .error = hda_error,
    .warn = hda_warn,
    .node_error = hda_node_error,

    .node_get = hda_node_get,
    .node_len = hda_node_len,
    .node_at = hda_node_at,
    .node_kind = hda_node_kind_of,
    .node_scalar = hda_node_scalar,
    .node_check_keys = hda_node_check_keys,
    .node_number = hda_node_number,
    .cfg_number = hda_cfg_number,
    .cfg_int = hda_cfg_int,
    .cfg_string = hda_cfg_string,
    .cfg_numbers = hda_cfg_numbers,

    .library_resolve = hda_library_resolve,
    .library_transducer = hda_library_transducer,
    .library_transducer_names = hda_library_transducer_names,
    .material_modulus = hda_material_modulus,

    .build_model = hda_build_model,
    .build_layer = hda_build_layer,
    .build_term = hda_build_term,
    .build_add = hda_build_add,
    .build_loop = hda_build_loop,
    .build_mass = hda_build_mass,

    .modes_solve = hda_modes_solve,
    .modes_free = hda_modes_free,
    .frf_ws_new = hda_frf_ws_new,
    .frf_ws_free = hda_frf_ws_free,
    .frf_solve = hda_frf_solve,

    .element_dofs = hda_model_element_dofs,
    .element_at = hda_model_element_at,
    .point_force = hda_model_point_force,
    .energy_elements = hda_energy_elements,
    .mode_lobes = hda_mode_lobes,
    .frf_point = hda_frf_point,

    .loss_mse = hda_loss_mse,
    .loss_complex = hda_loss_complex,
    .loss_half_power = hda_loss_half_power,
    .mode_at_own_frequency = hda_mode_at_own_frequency,
    .errmsg = hda_errmsg,

    .rule_number = hda_rule_number,
    .rule_list_number = hda_rule_list_number,
    .rule_list_len = hda_rule_list_len,
    .rulebook_kind = hda_rulebook_kind,
    .candidates_add = hda_candidates_add,
    .library_material = hda_library_material,
    .vprint = hda_vprint_named,
    .node_number_in = hda_node_number_in,
    .cfg_number_in = hda_cfg_number_in,
    .cfg_numbers_in = hda_cfg_numbers_in,
    .peak_search = hda_peak_search,
    .half_power_search = hda_half_power_search,
    .maximize = hda_maximize,
    .term_constant = hda_term_constant,

    .field_reserve = hda_field_reserve,
    .build_add_dofs = hda_build_add_dofs,
    .build_own_dof = hda_build_own_dof,
    .build_node = hda_build_node,
    .node_dof = hda_model_node_dof,
};

/* Returns the process-wide host table; owned by libhda, never freed. */
const hda_host *hda_host_services(void) { return &host; }
