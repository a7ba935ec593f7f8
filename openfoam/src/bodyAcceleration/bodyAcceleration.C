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

\*---------------------------------------------------------------------------*/

#include "bodyAcceleration.H"
#include "fvMatrices.H"
#include "addToRunTimeSelectionTable.H"

// * * * * * * * * * * * * * Static Member Functions * * * * * * * * * * * * //

namespace Foam
{
namespace fv
{
    defineTypeNameAndDebug(bodyAcceleration, 0);
    addToRunTimeSelectionTable(option, bodyAcceleration, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fv::bodyAcceleration::bodyAcceleration
(
    const word& sourceName,
    const word& modelType,
    const dictionary& dict,
    const fvMesh& mesh
)
:
    option(sourceName, modelType, dict, mesh),
    acceleration_("acceleration", dimAcceleration, Zero),
    alphaName_(),
    rhoPhase_("rho", dimDensity, Zero)
{
    read(dict);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::fv::bodyAcceleration::addSup
(
    fvMatrix<vector>& eqn,
    const label fieldi
)
{
    eqn += acceleration_;
}


void Foam::fv::bodyAcceleration::addSup
(
    const volScalarField& rho,
    fvMatrix<vector>& eqn,
    const label fieldi
)
{
    if (alphaName_.empty())
    {
        eqn += rho*acceleration_;
    }
    else
    {
        const volScalarField& alpha =
            mesh_.lookupObject<volScalarField>(alphaName_);
        eqn += (rhoPhase_*alpha)*acceleration_;
    }
}


bool Foam::fv::bodyAcceleration::read(const dictionary& dict)
{
    if (!option::read(dict))
    {
        return false;
    }

    coeffs_.readEntry("fields", fieldNames_);
    applied_.setSize(fieldNames_.size(), false);
    acceleration_.value() = coeffs_.get<vector>("acceleration");
    alphaName_ = coeffs_.getOrDefault<word>("alpha", word::null);
    if (!alphaName_.empty())
    {
        rhoPhase_.value() = coeffs_.get<scalar>("rho");
    }

    return true;
}


// ************************************************************************* //
