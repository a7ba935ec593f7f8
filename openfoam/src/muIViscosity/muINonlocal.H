/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\    /   O peration     |
    \\  /    A nd           | www.openfoam.com
     \\/     M anipulation  |
-------------------------------------------------------------------------------
    Copyright (C) 2026 pysilo developers
-------------------------------------------------------------------------------
License
    This file is part of pysilo, built on OpenFOAM.

    This is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by
    the Free Software Foundation, either version 3 of the License, or
    (at your option) any later version.

    It is distributed in the hope that it will be useful, but WITHOUT
    ANY WARRANTY; without even the implied warranty of MERCHANTABILITY or
    FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General Public License
    for more details.

    You should have received a copy of the GNU General Public License
    along with OpenFOAM.  If not, see <http://www.gnu.org/licenses/>.

Class
    Foam::viscosityModels::muINonlocal

Description
    Granular viscosity of the nonlocal granular fluidity model: the mu(I)
    rheology of muI with a fluidity g that obeys a steady Helmholtz equation
    (Kamrin and Koval's form),

        g = g_l + xi^2 lap(g),   g_l = |gd|/mu(I),
        xi = A d sqrt((mu_s + dmu - mu)/(dmu (mu - mu_s))),
        eta = min(p+/g, eta_max)

    With mu(I) = mu_s + dmu I/(I_0 + I) the cooperativity length reduces to
    xi^2 = A^2 d^2 I_0/(dmu I), so the equation is solved in the form

        k g - lap(g) = k g_l,   k = 1/xi^2 = dmu I/(I_0 A^2 d^2)

    which has no singularity where xi is unbounded (I -> 0 gives k -> 0:
    pure diffusion of fluidity from the flowing zones, the creep the model
    is for). Where p+ -> 0 (I -> infinity) k is capped at kMax = 1/xi_min^2,
    k = dmu |gd| d/max(I_0 A^2 d^2 sqrt(p+/rho_s), dmu |gd| d/kMax), which
    makes g local there without dividing by p+ = 0.

    The air: only cells with alpha >= 0.5 take part in the diffusion, and a
    face carries fluidity only between two such cells. So the free surface
    is a zero-flux boundary of the bulk (the same condition as the top and
    the orifice) and neither sources nor sinks fluidity. In the air g = g_l,
    so the air's cells keep the local viscosity they would have in muI.

    The local fluidity is the model's, g_l = |gd|/mu(I), from the shear
    rate; it is zero at rest, so a static zone is its own fixed point. (A
    local fluidity from the stress ratio eta |gd|/p+ of the last solve,
    Kamrin and Koval's form, is not offered: with the lagged eta its update
    g <- g_l(|gd|/g) is an unstable iteration, d/dmu of mu I/I(mu) being
    below -6 over the whole friction range, and its local limit missed muI's
    discharge by a factor of 7: docs/extensions.md.)

    The equation is solved each time the mixture's viscosity is corrected:
    in interFoam and granularInterFoam once per outer (PIMPLE) corrector,
    after the phase fraction and before the momentum equation, with the p
    and U of the previous corrector. Its solver is fvSolution's "fluidity" entry,
    its laplacian scheme "laplacian(fluidity)". With A = 0 the model is local,
    g = g_l on the cells and the boundary faces alike, and the equation is
    not assembled: muI to round-off.

    g is the field "fluidity" (not "g", the name of gravity), read from
    0/fluidity, whose boundary conditions carry the walls' g = 0, the zero
    gradient at the orifice and the top, and the insert's small fixed value.

    Usage, in a phase dictionary of constant/transportProperties:
    \verbatim
    granular
    {
        transportModel  muINonlocal;
        rho             0.60068;
        muINonlocalCoeffs
        {
            // all of muICoeffs, and
            A           0.5;        // nonlocal amplitude
            xi_min      1e-3;       // optional, xi where p+ -> 0
            alpha       alpha.granular; // optional, the phase fraction
            // optional: A rises linearly from 0 at continuationStart to
            // its value over continuationTime (a start on the flowing
            // branch; 0, the default: A throughout)
            continuationStart 15;
            continuationTime  5;
        }
    }
    \endverbatim

SourceFiles
    muINonlocal.C

\*---------------------------------------------------------------------------*/

#ifndef muINonlocal_H
#define muINonlocal_H

#include "muI.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace viscosityModels
{

/*---------------------------------------------------------------------------*\
                         Class muINonlocal Declaration
\*---------------------------------------------------------------------------*/

class muINonlocal
:
    public muI
{
    // Private data

        scalar A_;
        dimensionedScalar xiMin_;

        //- A rises from 0 at continuationStart_ to A_ over continuationTime_
        scalar continuationStart_;
        scalar continuationTime_;

        //- U's event number when g was last solved: g is solved once per
        //  change of U, however often the viscosity is corrected (muI's
        //  own UEvent_ marks the last viscosity update)
        label fluidityEvent_;
        word alphaName_;

        //- The fluidity
        volScalarField g_;


    // Private Member Functions

        void readNonlocalCoeffs();

        //- The amplitude at the current time: A, or on its way there
        scalar amplitude() const;

        //- k = 1/xi^2 of the bounded shear rate and p+
        tmp<volScalarField> inverseXiSquared
        (
            const volScalarField& gammaDot,
            const volScalarField& pPlus
        ) const;

        //- Solve for g with the bounded shear rate and p+
        void correctFluidity
        (
            const volScalarField& gammaDot,
            const volScalarField& pPlus
        );

        //- Solve for g, then eta = p+/g
        virtual tmp<volScalarField> eta
        (
            const volScalarField& gammaDot,
            const volScalarField& pPlus
        );


public:

    //- Runtime type information
    TypeName("muINonlocal");


    // Constructors

        muINonlocal
        (
            const word& name,
            const dictionary& viscosityProperties,
            const volVectorField& U,
            const surfaceScalarField& phi
        );


    //- Destructor
    virtual ~muINonlocal() = default;


    // Member Functions

        //- The fluidity
        const volScalarField& fluidity() const
        {
            return g_;
        }

        //- Read transportProperties dictionary
        virtual bool read(const dictionary& viscosityProperties);
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace viscosityModels
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
