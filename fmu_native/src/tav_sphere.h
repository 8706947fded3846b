/* tav_sphere.h - the planet's atmosphere of a level-4 flight: the C twin of
 * tavmodel.spherical.Sphere's mu_at and speed_of_sound (rotation omega is the flight's). */
#ifndef TAV_SPHERE_H
#define TAV_SPHERE_H

#include <stddef.h>

/* room for US 1976's layers (7): each holds a constant that contains the ballistic coefficient
 * (tav_sphere.c checks at compile time that the generated table fits) */
#define TAV_SPHERE_MAX_LAYERS 8

typedef struct {
    int kind; /* private to tav_sphere.c: isothermal, US 1976, tabulated ... */
    /* the rest is private to tav_sphere.c too. Plain numbers only, no pointer: the struct is
     * copied by value with the FMU state (memcpy-safe, no heap), and a serialized state stays
     * valid in another process (the tables are found by the planet's index) */
    int planet;          /* 0..3, or -1 for tav_sphere_isothermal */
    double mu_ground;    /* mu_at(0, 0) */
    double ln_mu_ground; /* isothermal: ln of the mu_ground it was made with */
    double lnk;          /* standard: ln k (US 1976) or ln(k/R_s) (tabulated), k = mu_scale */
    double e_low, e_high; /* the k-dependent constants of the continuations beyond the table */
    double q[TAV_SPHERE_MAX_LAYERS]; /* US 1976: ln(P_b M0/R* k/T_b), or P_b M0/R* k */
} TavSphere;

/* Sphere.isothermal(mu_ground): a non-dimensional level-4 flight (planet = 0 would use it;
 * the FMU refuses planet 0 at dynamics 4, but the flight tests and Flight(dynamics=4,
 * mu_ground=...) use it). 1, or 0 with the message of the ValueError Python raises. */
int tav_sphere_isothermal(TavSphere* s, double mu_ground, char* err, size_t size);

/* The atmosphere part of Sphere.of_planet(planet, ballistic_coefficient, rotation, atmosphere,
 * density_scale): planet_index 0..3 in the order of tavmodel.codes / the generated TAV_PLANETS
 * table, atmosphere 0 (the planet's isothermal atmosphere: mu_ground = density_scale p0/(g
 * beta), speed of sound of IsothermalAtmosphere) or 1 (its standard atmosphere: US 1976, or the
 * tabulated Mars/Venus/Titan one, its density times density_scale). 1, or 0 with the message
 * of the ValueError Python raises. */
int tav_sphere_of_planet(TavSphere* s, int planet_index, int atmosphere,
                         double ballistic_coefficient, double density_scale, char* err,
                         size_t size);

/* Sphere.mu_at(zeta, lnm), bit for bit; INFINITY where Python returns inf (the stage is
 * rejected by the right-hand side). Hot path: called ~13 times per solver step. */
double tav_sphere_mu(const TavSphere* s, double zeta, double lnm);

/* Sphere.mu_ground (mu_at(0, 0)) */
double tav_sphere_mu_ground(const TavSphere* s);

/* Sphere.speed_of_sound(zeta) in m/s, bit for bit (clamped to the atmosphere's range as
 * Python clamps); only for a sphere made by tav_sphere_of_planet. */
double tav_sphere_speed_of_sound(const TavSphere* s, double zeta);

#endif
