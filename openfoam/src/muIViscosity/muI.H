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
    Foam::viscosityModels::muI

Description
    Granular viscosity of the mu(I) rheology, for a phase of an
    incompressible (two-phase) mixture.

        eta = max(min(mu(I) p+ / max(|gd|, gammaDotMin), eta_max), eta_min)
        nu  = eta / rho

    |gd| = sqrt(2) |symm(grad U)|, p+ = max(p, 0) where p is the real
    pressure (in interFoam p = p_rgh + rho gh, not p_rgh), read from the
    object registry. Until p exists (interFoam builds its mixture before p)
    the material is taken to be at rest: eta = eta_max.

    rho, the density that turns eta into the kinematic nu, is the phase's
    own "rho" entry (the bulk density, as interFoam's phase dictionaries
    have it) unless muICoeffs gives one.

    Usage, in a phase dictionary of constant/transportProperties:
    \verbatim
    granular
    {
        transportModel  muI;
        rho             0.60068;
        muICoeffs
        {
            mu_s        0.62;
            dmu         0.48;
            I_0         0.6;
            d           1;
            rho_s       1;
            eta_max     1800;
            eta_min     1e-3;       // optional, default 0
            gammaDotMin 1e-8;       // optional, default 1e-8
            p           p;          // optional, name of the pressure field
        }
    }
    \endverbatim

SourceFiles
    muI.C

\*---------------------------------------------------------------------------*/

#ifndef muI_H
#define muI_H

#include "viscosityModel.H"
#include "dimensionedScalar.H"
#include "volFields.H"
#include "muILaw.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace viscosityModels
{

/*---------------------------------------------------------------------------*\
                             Class muI Declaration
\*---------------------------------------------------------------------------*/

class muI
:
    public viscosityModel
{
protected:

    // Protected data

        dictionary muICoeffs_;

        granular::muILaw law_;

        dimensionedScalar etaMax_;
        dimensionedScalar etaMin_;
        dimensionedScalar gammaDotMin_;
        dimensionedScalar rho_;
        word pName_;

        volScalarField nu_;

        //- The events of U and p that nu_ was made from: interFoam corrects
        //  the mixture after every MULES corrector too, with U and p as
        //  they were, and nu follows only them
        label UEvent_;
        label pEvent_;


    // Protected Member Functions

        //- Read the coefficients other than the friction law's
        void readCoeffs();

        //- The real pressure, or nullptr before the solver has made it
        const volScalarField* pressure() const;

        //- The granular viscosity eta from the bounded shear rate and p+,
        //  before the eta_max and eta_min bounds. Not const: a model with
        //  a state of its own (muINonlocal's fluidity) updates it here, on
        //  the shear rate and p+ that calcNu has already made.
        virtual tmp<volScalarField> eta
        (
            const volScalarField& gammaDot,
            const volScalarField& pPlus
        );

        //- Calculate and return the laminar viscosity
        tmp<volScalarField> calcNu();

        //- Construct with the name of the coefficients dictionary
        muI
        (
            const word& name,
            const dictionary& viscosityProperties,
            const volVectorField& U,
            const surfaceScalarField& phi,
            const word& coeffsName
        );


public:

    //- Runtime type information
    TypeName("muI");


    // Constructors

        //- Construct from components
        muI
        (
            const word& name,
            const dictionary& viscosityProperties,
            const volVectorField& U,
            const surfaceScalarField& phi
        );


    //- Destructor
    virtual ~muI() = default;


    // Member Functions

        //- The friction law
        const granular::muILaw& law() const
        {
            return law_;
        }

        //- The viscosity cap as a kinematic viscosity, eta_max/rho
        dimensionedScalar nuMax() const
        {
            return etaMax_/rho_;
        }

        //- Return the laminar viscosity
        virtual tmp<volScalarField> nu() const
        {
            return nu_;
        }

        //- Return the laminar viscosity for patch
        virtual tmp<scalarField> nu(const label patchi) const
        {
            return nu_.boundaryField()[patchi];
        }

        //- Correct the laminar viscosity, where U or p has changed
        virtual void correct();

        //- Read transportProperties dictionary
        virtual bool read(const dictionary& viscosityProperties);
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace viscosityModels
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
