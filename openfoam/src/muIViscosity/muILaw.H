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
    Foam::granular::muILaw

Description
    The mu(I) friction law of dense granular flow, in the one place that the
    viscosity model and the fluidity equation share.

        I      = |gd| d / sqrt(p+/rho_s)
        mu(I)  = mu_s + dmu I/(I_0 + I)

    mu is evaluated as
        mu_s + dmu |gd| d / (I_0 sqrt(p+/rho_s) + |gd| d)
    which equals the law for p+ > 0 and tends to mu_s + dmu (I -> infinity)
    as p+ -> 0, so it has no division by zero once |gd| > 0.

    Coefficients, read from the given dictionary (a muICoeffs):
    \verbatim
        mu_s        0.62;   // static friction coefficient
        dmu         0.48;   // mu(infinity) - mu_s
        I_0         0.6;    // inertial number of half the friction rise
        d           1;      // particle diameter [m]
        rho_s       1;      // grain density inside I [kg/m^3]
    \endverbatim

SourceFiles
    muILaw.C

\*---------------------------------------------------------------------------*/

#ifndef muILaw_H
#define muILaw_H

#include "dictionary.H"
#include "dimensionedScalar.H"
#include "volFields.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace granular
{

/*---------------------------------------------------------------------------*\
                           Class muILaw Declaration
\*---------------------------------------------------------------------------*/

class muILaw
{
    // Private data

        scalar mus_;
        scalar dmu_;
        scalar I0_;
        dimensionedScalar d_;
        dimensionedScalar rhos_;


public:

    // Constructors

        //- Construct from a coefficients dictionary
        explicit muILaw(const dictionary& coeffs);


    // Member Functions

        //- Re-read the coefficients
        void read(const dictionary& coeffs);

        scalar mus() const { return mus_; }
        scalar dmu() const { return dmu_; }
        scalar I0() const { return I0_; }
        const dimensionedScalar& d() const { return d_; }
        const dimensionedScalar& rhos() const { return rhos_; }

        //- Inertial number from the shear rate |gd| and p+ (finite at p+ = 0)
        tmp<volScalarField> I
        (
            const volScalarField& gammaDot,
            const volScalarField& pPlus
        ) const;

        //- Friction coefficient mu(I), singularity-free form (gammaDot > 0)
        tmp<volScalarField> mu
        (
            const volScalarField& gammaDot,
            const volScalarField& pPlus
        ) const;

        //- Friction coefficient of a given inertial number
        scalar mu(const scalar I) const
        {
            return mus_ + dmu_*I/(I0_ + I);
        }
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace granular
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
