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
    Foam::fv::bodyAcceleration

Description
    A uniform body acceleration a on the momentum equation: adds rho a, with
    the local (mixture) density, so that every phase feels it in proportion
    to its mass, as it would feel gravity. Given a phase fraction field and
    that phase's density, only that phase is accelerated: alpha rho_phase a.

    It carries the along-slope part of gravity in a periodic incline, where
    tilting g would put the drive into p_rgh, which a cyclic patch cannot
    carry.

Usage
    \verbatim
    slopeGravity
    {
        type            bodyAcceleration;
        libs            ("libbodyAcceleration.so");
        fields          (U);
        acceleration    (0.57 0 0);
        alpha           alpha.granular;  // optional: only this phase
        rho             0.60068;         // its density, with alpha
    }
    \endverbatim

SourceFiles
    bodyAcceleration.C

\*---------------------------------------------------------------------------*/

#ifndef bodyAcceleration_H
#define bodyAcceleration_H

#include "fvOption.H"
#include "dimensionedVector.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace fv
{

/*---------------------------------------------------------------------------*\
                      Class bodyAcceleration Declaration
\*---------------------------------------------------------------------------*/

class bodyAcceleration
:
    public option
{
    // Private data

        dimensionedVector acceleration_;

        //- Name of the phase fraction of the only phase accelerated, or empty
        word alphaName_;

        //- Density of that phase
        dimensionedScalar rhoPhase_;


public:

    //- Runtime type information
    TypeName("bodyAcceleration");


    // Constructors

        //- Construct from explicit source name and mesh
        bodyAcceleration
        (
            const word& sourceName,
            const word& modelType,
            const dictionary& dict,
            const fvMesh& mesh
        );


    // Member Functions

        //- Add a * V to an equation without density
        virtual void addSup(fvMatrix<vector>& eqn, const label fieldi);

        //- Add rho * a * V to a momentum equation
        virtual void addSup
        (
            const volScalarField& rho,
            fvMatrix<vector>& eqn,
            const label fieldi
        );

        //- Read the source dictionary
        virtual bool read(const dictionary& dict);
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace fv
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
